//! How typed values cross into JavaScript. Two ways exist: JSON text (`serde_json` here,
//! `JSON.parse` in the page) and a JS value built field by field by serde-wasm-bindgen.
//! [`to_js`] is the second, used for the page's small typed values (lists, ranges,
//! defaults); the report, the panel summary and the controls' state stay JSON text
//! because [`bench_boundary`] measures that text is faster for them (numbers in
//! BENCHMARKS.md): serde-wasm-bindgen makes one JS call per number, `JSON.parse` parses
//! the whole text natively.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use super::{js_error, performance};

/// `value` as a plain JS value (objects for structs and maps, arrays for sequences, `null`
/// for `None`): the JSON-compatible serde-wasm-bindgen serializer, so the value equals
/// `JSON.parse` of its JSON text.
pub(crate) fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsError> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&format!("could not convert the value for JavaScript: {e}")))
}

#[derive(Serialize)]
struct Crossing {
    /// Length of the JSON text (bytes).
    bytes: usize,
    /// Median µs of `serde_json::to_string` + `JSON.parse`.
    json_text_us: f64,
    /// Median µs of [`to_js`].
    serde_wasm_bindgen_us: f64,
}

#[derive(Serialize)]
struct Boundary {
    report: Crossing,
    summary: Crossing,
    state: Crossing,
    sliders: Crossing,
}

fn crossing<T: Serialize>(value: &T, clock: &dyn Fn() -> f64, reps: usize) -> Result<Crossing, JsError> {
    let text = serde_json::to_string(value).map_err(|e| JsError::new(&e.to_string()))?;
    let mut sink = 0usize;
    let json_text_us = 1e3
        * crate::bench::median_ms(clock, reps / 10 + 1, reps, &mut || {
            if let Ok(t) = serde_json::to_string(value) {
                if let Ok(v) = js_sys::JSON::parse(&t) {
                    sink += usize::from(v.is_object());
                }
            }
        });
    let serde_wasm_bindgen_us = 1e3
        * crate::bench::median_ms(clock, reps / 10 + 1, reps, &mut || {
            if let Ok(v) = to_js(value) {
                sink += usize::from(v.is_object());
            }
        });
    std::hint::black_box(sink);
    Ok(Crossing { bytes: text.len(), json_text_us, serde_wasm_bindgen_us })
}

/// Times both ways of handing the default scene's report, panel summary, controls' state
/// and slider ranges to JavaScript (`reps` repetitions per figure, `performance.now()`),
/// as JSON `{report|summary|state|sliders: {bytes, json_text_us, serde_wasm_bindgen_us}}`.
#[wasm_bindgen]
pub fn bench_boundary(reps: usize) -> Result<String, JsError> {
    let perf = performance()?;
    let clock = move || perf.now();
    let scene = crate::bench::reference_scene().map_err(js_error)?;
    let session = crate::interaction::Session::open(scene).map_err(js_error)?;
    let reps = reps.max(1);
    let b = Boundary {
        report: crossing(&session.report, &clock, reps)?,
        summary: crossing(&session.summary(), &clock, reps)?,
        state: crossing(&session.state(), &clock, reps)?,
        sliders: crossing(&session.sliders().map_err(js_error)?, &clock, reps)?,
    };
    serde_json::to_string(&b).map_err(|e| JsError::new(&e.to_string()))
}

/// The JSON text of `value` parsed by `JSON.parse` and [`to_js`] of it, re-serialised by
/// `JSON.stringify`: equal strings when both crossings give the same JS value (the
/// browser tests compare them for every value the page receives).
#[wasm_bindgen]
pub fn boundary_agreement_of_default_scene() -> Result<Vec<String>, JsError> {
    let scene = crate::bench::reference_scene().map_err(js_error)?;
    let session = crate::interaction::Session::open(scene).map_err(js_error)?;
    let mut out = vec![];
    let pair = |v: &dyn erased::Value, out: &mut Vec<String>| -> Result<(), JsError> {
        let (text, js) = v.both()?;
        let parsed = js_sys::JSON::parse(&text).map_err(|_| JsError::new("JSON.parse failed"))?;
        for x in [parsed, js] {
            out.push(js_sys::JSON::stringify(&x).map(String::from).map_err(|_| JsError::new("JSON.stringify failed"))?);
        }
        Ok(())
    };
    pair(&session.report, &mut out)?;
    pair(&session.summary(), &mut out)?;
    pair(&session.state(), &mut out)?;
    pair(&session.sliders().map_err(js_error)?, &mut out)?;
    Ok(out)
}

mod erased {
    use super::*;
    /// A serialisable value, object-safe: its JSON text and its [`to_js`] value.
    pub trait Value {
        fn both(&self) -> Result<(String, JsValue), JsError>;
    }
    impl<T: Serialize> Value for T {
        fn both(&self) -> Result<(String, JsValue), JsError> {
            let text = serde_json::to_string(self).map_err(|e| JsError::new(&e.to_string()))?;
            Ok((text, to_js(self)?))
        }
    }
}
