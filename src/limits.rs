//! Size limits on every input, so that a hostile scene or link cannot hang or exhaust
//! the page. They are far above any real hand (the largest built-in has 24 joints).

/// Fingers of a hand.
pub const MAX_FINGERS: usize = 16;
/// Joints of one finger.
pub const MAX_JOINTS_PER_FINGER: usize = 16;
/// Joints of a hand (`nq`).
pub const MAX_JOINTS: usize = 64;
/// Synergies (`nz`).
pub const MAX_SYNERGIES: usize = 64;
/// Contacts (`nc`).
pub const MAX_CONTACTS: usize = 64;
/// Characters of a name.
pub const MAX_NAME_LEN: usize = 128;
/// Bytes of a scene document (JSON text).
pub const MAX_SCENE_BYTES: usize = 1 << 20;
/// Characters of a share-link fragment.
pub const MAX_LINK_CHARS: usize = 1 << 20;
/// Pregrasps of one planner run.
pub const MAX_PREGRASPS: usize = 10_000;
/// Magnitude of any number of a scene. Far above any real length, angle, stiffness or
/// load, and far enough below `f64::MAX` that products in the analysis stay finite.
pub const MAX_MAGNITUDE: f64 = 1e15;
/// Triangles of a mesh object (`shared/robot-hands.md`, "Limits").
pub const MAX_MESH_TRIANGLES: usize = 200_000;
/// Bytes of a mesh file (an ASCII STL of 200,000 triangles is about 50 MB).
pub const MAX_MESH_BYTES: usize = 64 << 20;
/// Bytes of a robot description (URDF or MJCF text).
pub const MAX_DESCRIPTION_BYTES: usize = 2 << 20;
/// Movable joints of an imported hand (its `q`).
pub const MAX_ROBOT_JOINTS: usize = 64;
/// Movable joints of a robot description, the hand's and those above its `hand.root` (an
/// arm's, a humanoid's) together.
pub const MAX_DESCRIPTION_JOINTS: usize = 256;
/// Links (URDF) or bodies (MJCF) of a robot description.
pub const MAX_ROBOT_LINKS: usize = 256;
/// Nesting depth of the elements of an XML robot description (the bodies' chain is at
/// most [`MAX_ROBOT_LINKS`] deep; frames, defaults and the document's own levels add a few).
pub const MAX_XML_DEPTH: usize = 512;
/// Stack of a thread that runs the engine on untrusted input: the page's wasm (set at link
/// time in `.cargo/config.toml`) and the batch workers. A description nested to
/// [`MAX_XML_DEPTH`] needs about 1 MiB of it in a release build (parser and readers), 4 MiB
/// unoptimised.
pub const STACK_BYTES: usize = 8 << 20;
/// Nesting depth of MJCF `<default>` classes and `<include>` files.
pub const MAX_MJCF_NESTING: usize = 64;
