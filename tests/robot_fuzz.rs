//! The URDF and MJCF readers never panic: mutated and truncated copies of the bundled
//! descriptions and of small generated documents give a hand or an error.
#![cfg(not(target_arch = "wasm32"))]

use syngrasp::robot::{import, Format, ImportOptions, BUNDLED};
use syngrasp::Scene;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const PIECES: [&str; 24] = [
    "<",
    ">",
    "/>",
    "\"",
    "=",
    " ",
    "0",
    "-1",
    "1e308",
    "nan",
    "inf",
    "1.5",
    "<joint name=\"x\"/>",
    "<body>",
    "</body>",
    "<link name=\"l\"/>",
    "type=\"ball\"",
    "axis=\"0 0 0\"",
    "class=\"c\"",
    "<default>",
    "&amp;",
    "<!--",
    "quat=\"0 0 0 0\"",
    "<freejoint/>",
];

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(s.len() + 1);
        match rng.below(4) {
            0 => {
                let end = (at + rng.below(40)).min(s.len());
                s.drain(at..end);
            }
            1 => {
                let piece: Vec<char> = PIECES[rng.below(PIECES.len())].chars().collect();
                s.splice(at..at, piece);
            }
            2 => s.truncate(at),
            _ => {
                // Swap a digit: changes numbers, names and joint references alike.
                if let Some(c) = s.get_mut(at) {
                    if c.is_ascii_digit() {
                        *c = char::from(b'0' + rng.below(10) as u8);
                    }
                }
            }
        }
    }
    s.into_iter().collect()
}

fn check(format: Format, text: &str) {
    let opts = ImportOptions { file: "fuzz", ..Default::default() };
    if let Ok(h) = import(format, text, &opts) {
        // An imported hand analyses or errs, without panicking.
        let q = vec![0.1; h.model.nq()];
        let _ = h.model.kinematics(&h.placement, &q);
    }
}

#[test]
fn mutated_bundled_descriptions_never_panic() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for (_, format, _, text) in BUNDLED {
        // The LEAP files are long: fewer rounds on them.
        let rounds = if text.len() > 40_000 { 60 } else { 150 };
        for _ in 0..rounds {
            check(format, &mutate(&mut rng, text));
        }
    }
}

#[test]
fn generated_documents_never_panic() {
    let mut rng = Rng(7);
    for i in 0..400 {
        let mut s = String::new();
        let mjcf = i % 2 == 0;
        s.push_str(if mjcf {
            "<mujoco><default><joint axis=\"1 0 0\"/></default><worldbody><body name=\"p\">"
        } else {
            "<robot name=\"r\"><link name=\"l0\"/>"
        });
        for k in 0..rng.below(8) {
            if mjcf {
                s.push_str(&format!("<body name=\"b{k}\" pos=\"0.01 0 0\"><joint name=\"j{k}\"/>"));
            } else {
                let p = rng.below(k + 1);
                s.push_str(&format!(
                    "<link name=\"l{}\"/><joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{p}\"/><child link=\"l{}\"/><limit lower=\"-1\" upper=\"1\"/></joint>",
                    k + 1,
                    k + 1
                ));
            }
        }
        s.push_str(if mjcf { "</body></worldbody></mujoco>" } else { "</robot>" });
        let text = if rng.below(2) == 0 { mutate(&mut rng, &s) } else { s };
        check(if mjcf { Format::Mjcf } else { Format::Urdf }, &text);
    }
}

#[test]
fn oversized_and_deep_documents_are_errors() {
    let big = format!("<robot name=\"r\">{}</robot>", " ".repeat(3 << 20));
    let e = import(Format::Urdf, &big, &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("bytes, at most"), "{e}");
    let deep =
        format!("<mujoco><worldbody>{}{}</worldbody></mujoco>", "<body><joint/>".repeat(300), "</body>".repeat(300));
    assert!(import(Format::Mjcf, &deep, &ImportOptions::default()).is_err());
    let many: String = (0..300).map(|i| format!("<link name=\"l{i}\"/>")).collect();
    let e = import(Format::Urdf, &format!("<robot name=\"r\">{many}</robot>"), &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("256"), "{e}");
}

#[test]
fn mutated_scene_hands_never_panic() {
    let mut rng = Rng(99);
    let text = BUNDLED[1].3; // Barrett, the smallest
    for _ in 0..60 {
        let doc = serde_json::json!({
            "version": 1,
            "hand": { "urdf": "fuzz.urdf", "text": mutate(&mut rng, text) },
            "contacts": [ { "link": "finger_1_dist_link", "point": [0, 0, 0] }, { "finger": 1, "tip": true } ]
        });
        if let Ok(s) = Scene::from_value(&doc) {
            let _ = syngrasp::analyze(&s);
        }
    }
}
