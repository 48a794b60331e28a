//! A serde `Serializer` that builds Python objects directly from the engine's typed
//! results (the report, a plan, a scene), without writing and re-reading JSON text. It
//! gives what reading the result's JSON text gives: objects as dicts, numbers as int or
//! float, `None` (and every non-finite number, which the engine serialises as unit) as
//! `None`, and every matrix (a non-empty list of equal, non-empty rows of floats) as a
//! float64 numpy array of shape (rows, cols).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString};
use pyo3::IntoPyObjectExt;
use serde::ser::{self, Serialize};

use crate::array;

/// A serialised value: a float, a row of floats, or a finished Python object. Rows stay
/// Rust vectors until their parent decides between a matrix and a list.
pub(crate) enum Node<'py> {
    Float(f64),
    Row(Vec<f64>),
    Obj(Bound<'py, PyAny>),
}

impl<'py> Node<'py> {
    pub(crate) fn into_py(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self {
            Node::Float(x) => PyFloat::new(py, x).into_any(),
            Node::Row(r) => PyList::new(py, r)?.into_any(),
            Node::Obj(o) => o,
        })
    }

    /// The list of `nodes`: a row when every one is a float, a numpy matrix when every
    /// one is a row of the same non-zero length, a Python list otherwise.
    pub(crate) fn list(py: Python<'py>, nodes: Vec<Node<'py>>) -> PyResult<Node<'py>> {
        if !nodes.is_empty() && nodes.iter().all(|n| matches!(n, Node::Float(_))) {
            return Ok(Node::Row(nodes.iter().map(|n| if let Node::Float(x) = n { *x } else { 0.0 }).collect()));
        }
        let cols = match nodes.first() {
            Some(Node::Row(r)) => r.len(),
            _ => 0,
        };
        if cols > 0 && nodes.iter().all(|n| matches!(n, Node::Row(r) if r.len() == cols)) {
            let mut flat = Vec::with_capacity(nodes.len() * cols);
            for n in &nodes {
                if let Node::Row(r) = n {
                    flat.extend_from_slice(r);
                }
            }
            return array(py, &flat, nodes.len(), cols).map(Node::Obj);
        }
        let l = PyList::empty(py);
        for n in nodes {
            l.append(n.into_py(py)?)?;
        }
        Ok(Node::Obj(l.into_any()))
    }
}

/// `value` as a Python object (see the module docs).
pub(crate) fn to_py<'py, T: Serialize + ?Sized>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    value.serialize(ToPy(py)).map_err(|e| e.0)?.into_py(py)
}

/// A Python error carried through serde.
#[derive(Debug)]
pub(crate) struct Error(PyErr);

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for Error {}

impl ser::Error for Error {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Error(pyo3::exceptions::PyValueError::new_err(msg.to_string()))
    }
}

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Error(e)
    }
}

type Result<'py> = std::result::Result<Node<'py>, Error>;

#[derive(Clone, Copy)]
struct ToPy<'py>(Python<'py>);

impl<'py> ToPy<'py> {
    fn obj(self, o: Bound<'py, PyAny>) -> Result<'py> {
        Ok(Node::Obj(o))
    }
    fn int<I: IntoPyObject<'py>>(self, i: I) -> Result<'py> {
        let o = i.into_bound_py_any(self.0)?;
        Ok(Node::Obj(o))
    }
    fn none(self) -> Result<'py> {
        Ok(Node::Obj(self.0.None().into_bound(self.0)))
    }
}

struct Seq<'py> {
    py: Python<'py>,
    nodes: Vec<Node<'py>>,
}

struct Dict<'py> {
    py: Python<'py>,
    dict: Bound<'py, PyDict>,
    key: Option<Bound<'py, PyAny>>,
}

impl<'py> ser::Serializer for ToPy<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    type SerializeSeq = Seq<'py>;
    type SerializeTuple = Seq<'py>;
    type SerializeTupleStruct = Seq<'py>;
    type SerializeTupleVariant = Seq<'py>;
    type SerializeMap = Dict<'py>;
    type SerializeStruct = Dict<'py>;
    type SerializeStructVariant = Dict<'py>;

    fn serialize_bool(self, v: bool) -> Result<'py> {
        self.obj(PyBool::new(self.0, v).to_owned().into_any())
    }
    fn serialize_i8(self, v: i8) -> Result<'py> {
        self.int(v)
    }
    fn serialize_i16(self, v: i16) -> Result<'py> {
        self.int(v)
    }
    fn serialize_i32(self, v: i32) -> Result<'py> {
        self.int(v)
    }
    fn serialize_i64(self, v: i64) -> Result<'py> {
        self.int(v)
    }
    fn serialize_u8(self, v: u8) -> Result<'py> {
        self.int(v)
    }
    fn serialize_u16(self, v: u16) -> Result<'py> {
        self.int(v)
    }
    fn serialize_u32(self, v: u32) -> Result<'py> {
        self.int(v)
    }
    fn serialize_u64(self, v: u64) -> Result<'py> {
        self.int(v)
    }
    fn serialize_f32(self, v: f32) -> Result<'py> {
        self.serialize_f64(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<'py> {
        // JSON text has no NaN or infinity: serde_json writes them as null.
        if v.is_finite() {
            Ok(Node::Float(v))
        } else {
            self.none()
        }
    }
    fn serialize_char(self, v: char) -> Result<'py> {
        self.serialize_str(v.encode_utf8(&mut [0; 4]))
    }
    fn serialize_str(self, v: &str) -> Result<'py> {
        self.obj(PyString::new(self.0, v).into_any())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<'py> {
        let nodes = v.iter().map(|&b| self.int(b)).collect::<std::result::Result<Vec<_>, _>>()?;
        Ok(Node::list(self.0, nodes)?)
    }
    fn serialize_none(self) -> Result<'py> {
        self.none()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<'py> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<'py> {
        self.none()
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<'py> {
        self.none()
    }
    fn serialize_unit_variant(self, _name: &'static str, _index: u32, variant: &'static str) -> Result<'py> {
        self.serialize_str(variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _name: &'static str, value: &T) -> Result<'py> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<'py> {
        let d = PyDict::new(self.0);
        d.set_item(variant, value.serialize(self)?.into_py(self.0)?)?;
        self.obj(d.into_any())
    }
    fn serialize_seq(self, len: Option<usize>) -> std::result::Result<Seq<'py>, Error> {
        Ok(Seq { py: self.0, nodes: Vec::with_capacity(len.unwrap_or(0)) })
    }
    fn serialize_tuple(self, len: usize) -> std::result::Result<Seq<'py>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _name: &'static str, len: usize) -> std::result::Result<Seq<'py>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
        len: usize,
    ) -> std::result::Result<Seq<'py>, Error> {
        // serde_json writes {"variant": [...]}; no engine result has one.
        Err(ser::Error::custom(format!("tuple variants are not supported ({len} fields)")))
    }
    fn serialize_map(self, _len: Option<usize>) -> std::result::Result<Dict<'py>, Error> {
        Ok(Dict { py: self.0, dict: PyDict::new(self.0), key: None })
    }
    fn serialize_struct(self, _name: &'static str, len: usize) -> std::result::Result<Dict<'py>, Error> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> std::result::Result<Dict<'py>, Error> {
        Err(ser::Error::custom(format!("struct variants are not supported ({variant})")))
    }
}

impl<'py> Seq<'py> {
    fn push<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Error> {
        self.nodes.push(value.serialize(ToPy(self.py))?);
        Ok(())
    }
    fn finish(self) -> Result<'py> {
        Ok(Node::list(self.py, self.nodes)?)
    }
}

impl<'py> ser::SerializeSeq for Seq<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Error> {
        self.push(value)
    }
    fn end(self) -> Result<'py> {
        self.finish()
    }
}

impl<'py> ser::SerializeTuple for Seq<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Error> {
        self.push(value)
    }
    fn end(self) -> Result<'py> {
        self.finish()
    }
}

impl<'py> ser::SerializeTupleStruct for Seq<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Error> {
        self.push(value)
    }
    fn end(self) -> Result<'py> {
        self.finish()
    }
}

impl<'py> ser::SerializeTupleVariant for Seq<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Error> {
        self.push(value)
    }
    fn end(self) -> Result<'py> {
        self.finish()
    }
}

impl<'py> Dict<'py> {
    fn set<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> std::result::Result<(), Error> {
        let v = value.serialize(ToPy(self.py))?.into_py(self.py)?;
        self.dict.set_item(key, v)?;
        Ok(())
    }
}

impl<'py> ser::SerializeMap for Dict<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> std::result::Result<(), Error> {
        // JSON keys are strings: serde_json writes a number key as its text.
        let k = match key.serialize(ToPy(self.py))? {
            Node::Float(x) => PyString::new(self.py, &x.to_string()).into_any(),
            Node::Obj(o) if o.is_instance_of::<PyString>() => o,
            Node::Obj(o) => o.str()?.into_any(),
            Node::Row(_) => return Err(ser::Error::custom("a map key must be a string")),
        };
        self.key = Some(k);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Error> {
        let k = self.key.take().ok_or_else(|| <Error as ser::Error>::custom("a map value without its key"))?;
        let v = value.serialize(ToPy(self.py))?.into_py(self.py)?;
        self.dict.set_item(k, v)?;
        Ok(())
    }
    fn end(self) -> Result<'py> {
        Ok(Node::Obj(self.dict.into_any()))
    }
}

impl<'py> ser::SerializeStruct for Dict<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> std::result::Result<(), Error> {
        self.set(key, value)
    }
    fn end(self) -> Result<'py> {
        Ok(Node::Obj(self.dict.into_any()))
    }
}

impl<'py> ser::SerializeStructVariant for Dict<'py> {
    type Ok = Node<'py>;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> std::result::Result<(), Error> {
        self.set(key, value)
    }
    fn end(self) -> Result<'py> {
        Ok(Node::Obj(self.dict.into_any()))
    }
}
