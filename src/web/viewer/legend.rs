//! What the [`Viewer`] tells the page about its picture: the layers that are on, the
//! legend of the roles drawn, the wrench-space inset's panels.

use super::*;

#[wasm_bindgen]
impl Viewer {
    /// Turns a layer on or off (a name of `interaction::layers::LAYERS`: `object`,
    /// `normals`, `forces`, `cones`, `kinematic_ellipsoid`, `force_ellipsoid`, `ghost`,
    /// `frames`, `wrench_space`). Takes effect at the next [`Viewer::show`].
    pub fn set_layer(&mut self, name: &str, on: bool) -> Result<(), JsError> {
        crate::interaction::layers::set(&mut self.layers, name, on).map_err(|e| JsError::new(&e.to_string()))
    }

    /// The wrench-space inset as JSON: `{"on", "force_closure", "epsilon", "torque_scale",
    /// "note", "panels": [{"label", "left", "bottom", "size_x", "size_y"}]}`, the panels'
    /// regions as fractions of the frame's width and height from its lower-left corner
    /// (`on` false and no panels while the `wrench_space` layer is off).
    pub fn wrench_inset_json(&self) -> String {
        #[derive(serde::Serialize)]
        struct Panel {
            label: &'static str,
            left: f64,
            bottom: f64,
            size_x: f64,
            size_y: f64,
        }
        #[derive(serde::Serialize)]
        struct InsetView<'a> {
            on: bool,
            #[serde(skip_serializing_if = "Option::is_none")]
            force_closure: Option<bool>,
            #[serde(skip_serializing_if = "Option::is_none")]
            epsilon: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            torque_scale: Option<Option<f64>>,
            #[serde(skip_serializing_if = "Option::is_none")]
            note: Option<&'a Option<String>>,
            panels: Vec<Panel>,
        }
        let Some(inset) = &self.inset else {
            let off = InsetView {
                on: false,
                force_closure: None,
                epsilon: None,
                torque_scale: None,
                note: None,
                panels: vec![],
            };
            return json_text(&off);
        };
        let i = &inset.info;
        let (w, h) = (f64::from(self.width.max(1)), f64::from(self.height.max(1)));
        let regions = inset::Inset::regions(Viewport::new_at_origo(self.width.max(1), self.height.max(1)));
        let panels = i
            .panels
            .iter()
            .zip(regions)
            .map(|(p, [x, y, sx, sy])| Panel {
                label: p.label,
                left: f64::from(x) / w,
                bottom: f64::from(y) / h,
                size_x: f64::from(sx) / w,
                size_y: f64::from(sy) / h,
            })
            .collect();
        json_text(&InsetView {
            on: true,
            force_closure: Some(i.force_closure),
            epsilon: Some(i.epsilon),
            torque_scale: Some(i.torque_scale),
            note: Some(&i.note),
            panels,
        })
    }

    /// Which layers are on, `{object: true, normals: true, ...}` (`layers::LayerStates`).
    pub fn layers(&self) -> Result<JsValue, JsError> {
        crate::web::boundary::to_js(&crate::interaction::layers::LayerStates(self.layers))
    }

    /// The legend of the current scene as JSON text:
    /// `[{"role": "Fingertip", "label": "fingertip", "color": "#e87d1e", "detail": null}, ...]`
    /// (`detail`: the true semi-axes of an ellipsoid and its drawing scale).
    pub fn legend(&self) -> String {
        let entries: Vec<LegendEntry> = self
            .legend
            .iter()
            .map(|(role, detail)| {
                let ([r, g, b], _, label) = style(*role);
                LegendEntry {
                    color: format!("#{r:02x}{g:02x}{b:02x}"),
                    detail: detail.as_deref(),
                    label,
                    role: format!("{role:?}"),
                }
            })
            .collect();
        json_text(&entries)
    }
}

/// One entry of [`Viewer::legend`].
#[derive(serde::Serialize)]
struct LegendEntry<'a> {
    color: String,
    detail: Option<&'a str>,
    label: &'a str,
    role: String,
}
