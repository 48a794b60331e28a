//! The materials of the view: the colour of each role, three-d's lit material for full
//! frames and the diffuse-only GLSL material of draft frames.

use three_d::{
    Blend, ColorMapping, Context, CpuMaterial, EffectMaterialId, Light, LightId, Material, MaterialType,
    PhysicalMaterial, Program, RenderStates, Srgba, ToneMapping, WriteMask,
};

use crate::viz::Role;

/// The colour of each role (sRGB), its opacity, and the words the legend uses for it.
pub(super) fn style(role: Role) -> ([u8; 3], u8, &'static str) {
    match role {
        Role::Link => ([0x8c, 0xa0, 0xb8], 255, "link"),
        Role::Joint => ([0x2f, 0x3e, 0x50], 255, "joint"),
        Role::Fingertip => ([0xe8, 0x7d, 0x1e], 255, "fingertip"),
        Role::Contact => ([0xd6, 0x27, 0x28], 255, "contact point"),
        Role::Normal => ([0x2c, 0xa0, 0x2c], 255, "contact normal"),
        Role::Force => ([0x94, 0x67, 0xbd], 255, "contact force (best internal forces)"),
        Role::Object => ([0x7f, 0xb3, 0xd5], 110, "object"),
        Role::KinematicEllipsoid => ([0x17, 0xbe, 0xcf], 95, "kinematic manipulability ellipsoid"),
        Role::ForceEllipsoid => ([0xbc, 0xbd, 0x22], 95, "force manipulability ellipsoid"),
        Role::FrictionCone => ([0xe3, 0x77, 0xc2], 70, "friction cone"),
        Role::FrameX => ([0xe4, 0x1a, 0x1c], 255, "frame x"),
        Role::FrameY => ([0x4d, 0xaf, 0x4a], 255, "frame y"),
        Role::FrameZ => ([0x37, 0x7e, 0xb8], 255, "frame z"),
        Role::Ghost => ([0x9a, 0xa5, 0xb1], 90, "reference posture (synergy preview)"),
        Role::WrenchForces => ([0x1f, 0x77, 0xb4], 120, "force section of the wrench space (τ = 0)"),
        Role::WrenchTorques => ([0xd6, 0x61, 0x1e], 120, "torque section of the wrench space (f = 0)"),
        Role::EpsilonBall => ([0x2c, 0xa0, 0x2c], 140, "epsilon ball"),
        Role::WorstDirection => ([0xc0, 0x10, 0x30], 255, "worst direction (facet nearest the origin)"),
    }
}

pub(super) fn color(role: Role) -> Srgba {
    let ([r, g, b], a, _) = style(role);
    Srgba::new(r, g, b, a)
}

/// The material of the shapes of one colour: three-d's default lit material with the
/// colour as albedo, or for draft frames ([`super::Viewer::set_draft`]) the same colour under
/// the same lights, diffuse only ([`DraftMaterial`]).
pub(super) fn material(context: &Context, colour: Srgba, transparent: bool, draft: bool) -> ShapeMaterial {
    let cpu = CpuMaterial { albedo: colour, roughness: 0.55, metallic: 0.0, ..Default::default() };
    if draft {
        return ShapeMaterial::Draft(DraftMaterial { albedo: colour, transparent });
    }
    ShapeMaterial::Full(Box::new(if transparent {
        PhysicalMaterial::new_transparent(context, &cpu)
    } else {
        PhysicalMaterial::new_opaque(context, &cpu)
    }))
}

/// The material of a mesh in a full or a draft frame.
#[derive(Clone)]
pub(super) enum ShapeMaterial {
    Full(Box<PhysicalMaterial>),
    Draft(DraftMaterial),
}

impl ShapeMaterial {
    pub(super) fn inner(&self) -> &dyn Material {
        match self {
            ShapeMaterial::Full(m) => m.as_ref(),
            ShapeMaterial::Draft(m) => m,
        }
    }
}

impl Material for ShapeMaterial {
    fn fragment_shader_source(&self, lights: &[&dyn Light]) -> String {
        self.inner().fragment_shader_source(lights)
    }
    fn id(&self) -> EffectMaterialId {
        self.inner().id()
    }
    fn use_uniforms(&self, program: &Program, viewer: &dyn three_d::Viewer, lights: &[&dyn Light]) {
        self.inner().use_uniforms(program, viewer, lights)
    }
    fn render_states(&self) -> RenderStates {
        self.inner().render_states()
    }
    fn material_type(&self) -> MaterialType {
        self.inner().material_type()
    }
}

/// The material of draft frames: the diffuse part of three-d's lit material under the
/// same ambient and directional lights (no specular highlight), then the same tone and
/// colour mapping. A software rasteriser (SwiftShader, the headless browser's) spends
/// most of a frame in the fragment shader, and three-d's physically based one evaluates
/// a Cook-Torrance specular term per light and pixel.
#[derive(Clone)]
pub(super) struct DraftMaterial {
    albedo: Srgba,
    transparent: bool,
}

/// Diffuse share of three-d's lit material for a dielectric (`1 - F`, with F0 = 0.04 at
/// normal incidence and the roughness used here), over pi as in its shader.
pub(super) const DRAFT_DIFFUSE: f32 = 0.96 / std::f32::consts::PI;

impl DraftMaterial {
    /// The lights the shader reads (ambient and shadowless directional ones: the ids
    /// without their feature bit), with their index among `lights` (three-d names a
    /// light's uniforms after it) and whether it is the ambient one.
    pub(super) fn used_lights(lights: &[&dyn Light]) -> Vec<(usize, bool)> {
        lights
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let id = l.id();
                if id == LightId::AmbientLightBase {
                    Some((i, true))
                } else if id == LightId::DirectionalLightBase {
                    Some((i, false))
                } else {
                    None
                }
            })
            .collect()
    }
}

impl Material for DraftMaterial {
    fn fragment_shader_source(&self, lights: &[&dyn Light]) -> String {
        let mut uniforms = String::new();
        let mut light = String::from("vec3(0.0)");
        for (i, ambient) in Self::used_lights(lights) {
            if ambient {
                uniforms.push_str("uniform vec3 ambientColor;\n");
                light.push_str(" + ambientColor");
            } else {
                uniforms.push_str(&format!("uniform vec3 color{i};\nuniform vec3 direction{i};\n"));
                light.push_str(&format!(" + {DRAFT_DIFFUSE:?} * color{i} * max(0.001, dot(n, -direction{i}))"));
            }
        }
        format!(
            "{uniforms}uniform vec4 albedo;\nin vec3 nor;\nin vec4 col;\nlayout (location = 0) out vec4 outColor;\n{}{}\n\
             void main() {{\n\
             vec3 n = normalize(gl_FrontFacing ? nor : -nor);\n\
             vec4 surface = albedo * col;\n\
             outColor = vec4(color_mapping(tone_mapping(surface.rgb * ({light}))), surface.a);\n\
             }}\n",
            ToneMapping::fragment_shader_source(),
            ColorMapping::fragment_shader_source(),
        )
    }

    fn id(&self) -> EffectMaterialId {
        // In the range three-d leaves to other crates' materials (below 0x5000).
        EffectMaterialId(0x0d00)
    }

    fn use_uniforms(&self, program: &Program, viewer: &dyn three_d::Viewer, lights: &[&dyn Light]) {
        viewer.tone_mapping().use_uniforms(program);
        viewer.color_mapping().use_uniforms(program);
        program.use_uniform("albedo", self.albedo.to_linear_srgb());
        for (i, _) in Self::used_lights(lights) {
            lights[i].use_uniforms(program, i as u32);
        }
    }

    fn render_states(&self) -> RenderStates {
        if self.transparent {
            RenderStates { write_mask: WriteMask::COLOR, blend: Blend::TRANSPARENCY, ..Default::default() }
        } else {
            RenderStates::default()
        }
    }

    fn material_type(&self) -> MaterialType {
        if self.transparent {
            MaterialType::Transparent
        } else {
            MaterialType::Opaque
        }
    }
}
