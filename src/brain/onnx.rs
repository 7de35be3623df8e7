//! A small ONNX writer: a graph of standard operators, its weights as initializers, encoded as the
//! ONNX protobuf (`onnx.proto`, IR version 8, the default domain at opset 17) without a protobuf
//! library: only the handful of messages and fields a net's graph uses.

/// The opset the graphs use (ONNX 1.12, onnxruntime 1.12 and later).
pub const OPSET: i64 = 17;
/// The IR version that opset ships with.
const IR_VERSION: i64 = 8;

/// An element type of a tensor (`TensorProto.DataType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elem {
    /// 32-bit float.
    Float = 1,
    /// 64-bit integer.
    Int64 = 7,
}

/// A dimension of an input's or output's shape: fixed, or named (`batch`).
#[derive(Debug, Clone, Copy)]
pub enum Dim {
    /// A fixed size.
    Fixed(usize),
    /// Any size, named (a batch).
    Named(&'static str),
}

/// An operator's attribute.
#[derive(Debug, Clone)]
pub enum Attr {
    /// A named integer.
    Int(&'static str, i64),
    /// A named list of integers.
    Ints(&'static str, Vec<i64>),
}

/// A graph being built: nodes in order, weights, and its named inputs and outputs.
#[derive(Debug, Default)]
pub struct Graph {
    nodes: Vec<Vec<u8>>,
    initializers: Vec<Vec<u8>>,
    inputs: Vec<Vec<u8>>,
    outputs: Vec<Vec<u8>>,
    next_name: usize,
}

impl Graph {
    /// A fresh name for an intermediate value (`t7`).
    pub fn fresh(&mut self) -> String {
        self.next_name += 1;
        format!("t{}", self.next_name)
    }

    /// A graph input, float, of `dims`.
    pub fn input(&mut self, name: &str, dims: &[Dim], doc: &str) {
        self.inputs.push(value_info(name, Elem::Float, dims, doc));
    }

    /// A graph output of `elem` and `dims`, computed by some node as `name`.
    pub fn output(&mut self, name: &str, elem: Elem, dims: &[Dim], doc: &str) {
        self.outputs.push(value_info(name, elem, dims, doc));
    }

    /// A float constant of `dims` (row-major `values`), returned by name.
    pub fn constant(&mut self, dims: &[usize], values: &[f32]) -> String {
        // TensorProto.float_data (4), packed little-endian floats.
        let packed: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.tensor(dims, Elem::Float, 4, &packed)
    }

    /// An int64 constant of `dims`, returned by name.
    pub fn constant_i64(&mut self, dims: &[usize], values: &[i64]) -> String {
        // TensorProto.int64_data (7), packed varints.
        let mut packed = Vec::new();
        for v in values {
            varint(&mut packed, *v as u64);
        }
        self.tensor(dims, Elem::Int64, 7, &packed)
    }

    /// An initializer of `dims` and `elem`, its values packed in field `data_field`.
    fn tensor(&mut self, dims: &[usize], elem: Elem, data_field: u32, packed: &[u8]) -> String {
        let name = format!("c{}", self.initializers.len());
        let mut t = Vec::new();
        for d in dims {
            varint_field(&mut t, 1, *d as u64);
        }
        varint_field(&mut t, 2, elem as u64);
        bytes_field(&mut t, data_field, packed);
        bytes_field(&mut t, 8, name.as_bytes());
        self.initializers.push(t);
        name
    }

    /// A node `op` reading `inputs` and writing `outputs`.
    pub fn node(&mut self, op: &str, inputs: &[&str], outputs: &[&str], attrs: &[Attr]) {
        let mut n = Vec::new();
        for i in inputs {
            bytes_field(&mut n, 1, i.as_bytes());
        }
        for o in outputs {
            bytes_field(&mut n, 2, o.as_bytes());
        }
        bytes_field(&mut n, 3, format!("n{}", self.nodes.len()).as_bytes());
        bytes_field(&mut n, 4, op.as_bytes());
        for a in attrs {
            bytes_field(&mut n, 5, &attribute(a));
        }
        self.nodes.push(n);
    }

    /// A one-output node, its output a fresh name.
    pub fn op(&mut self, op: &str, inputs: &[&str], attrs: &[Attr]) -> String {
        let out = self.fresh();
        self.node(op, inputs, &[&out], attrs);
        out
    }

    /// The model: this graph named `name`, with `doc` as its documentation.
    pub fn model(&self, name: &str, doc: &str) -> Vec<u8> {
        let mut g = Vec::new();
        for n in &self.nodes {
            bytes_field(&mut g, 1, n);
        }
        bytes_field(&mut g, 2, name.as_bytes());
        for t in &self.initializers {
            bytes_field(&mut g, 5, t);
        }
        bytes_field(&mut g, 10, doc.as_bytes());
        for i in &self.inputs {
            bytes_field(&mut g, 11, i);
        }
        for o in &self.outputs {
            bytes_field(&mut g, 12, o);
        }
        let mut m = Vec::new();
        varint_field(&mut m, 1, IR_VERSION as u64);
        bytes_field(&mut m, 2, b"neurogen");
        bytes_field(&mut m, 3, env!("CARGO_PKG_VERSION").as_bytes());
        bytes_field(&mut m, 6, doc.as_bytes());
        bytes_field(&mut m, 7, &g);
        let mut opset = Vec::new();
        bytes_field(&mut opset, 1, b"");
        varint_field(&mut opset, 2, OPSET as u64);
        bytes_field(&mut m, 8, &opset);
        m
    }
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8 & 0x7f) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn varint_field(out: &mut Vec<u8>, field: u32, v: u64) {
    varint(out, u64::from(field) << 3);
    varint(out, v);
}

fn bytes_field(out: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    varint(out, (u64::from(field) << 3) | 2);
    varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

fn attribute(a: &Attr) -> Vec<u8> {
    // AttributeProto: name 1, i 3, ints 8, type 20 (INT 2, INTS 7).
    let mut out = Vec::new();
    match a {
        Attr::Int(name, v) => {
            bytes_field(&mut out, 1, name.as_bytes());
            varint_field(&mut out, 3, *v as u64);
            varint_field(&mut out, 20, 2);
        }
        Attr::Ints(name, vs) => {
            bytes_field(&mut out, 1, name.as_bytes());
            for v in vs {
                varint_field(&mut out, 8, *v as u64);
            }
            varint_field(&mut out, 20, 7);
        }
    }
    out
}

/// A ValueInfoProto: a name and a tensor type (element type, shape).
fn value_info(name: &str, elem: Elem, dims: &[Dim], doc: &str) -> Vec<u8> {
    let mut shape = Vec::new();
    for d in dims {
        let mut dim = Vec::new();
        match d {
            Dim::Fixed(n) => varint_field(&mut dim, 1, *n as u64),
            Dim::Named(s) => bytes_field(&mut dim, 2, s.as_bytes()),
        }
        bytes_field(&mut shape, 1, &dim);
    }
    let mut tensor = Vec::new();
    varint_field(&mut tensor, 1, elem as u64);
    bytes_field(&mut tensor, 2, &shape);
    let mut ty = Vec::new();
    bytes_field(&mut ty, 1, &tensor);
    let mut v = Vec::new();
    bytes_field(&mut v, 1, name.as_bytes());
    bytes_field(&mut v, 2, &ty);
    bytes_field(&mut v, 3, doc.as_bytes());
    v
}

/// A dense layer's sums computed as the simulator computes each unit's: its bias, then each
/// input's weight times the input added in input order, one float operation at a time (a MatMul
/// would be the same net rounded another way). `columns` are the inputs, each `[batch, 1]`;
/// `weights[i]` the weights from input `i` to each unit; the sums are `[batch, units]`.
pub fn ordered_sums(g: &mut Graph, columns: &[String], weights: &[Vec<f32>], bias: &[f32]) -> String {
    let mut acc = g.constant(&[bias.len()], bias);
    for (x, w) in columns.iter().zip(weights) {
        let w = g.constant(&[w.len()], w);
        let term = g.op("Mul", &[x, &w], &[]);
        acc = g.op("Add", &[&acc, &term], &[]);
    }
    if columns.is_empty() {
        // A layer with no inputs: its bias, as a batch of rows.
        let zero = g.constant(&[1, 1], &[0.0]);
        acc = g.op("Add", &[&acc, &zero], &[]);
    }
    acc
}

/// `x` (`[batch, n]`) split into its `n` columns, each `[batch, 1]`.
pub fn columns(g: &mut Graph, x: &str, n: usize) -> Vec<String> {
    match n {
        0 => Vec::new(),
        1 => vec![x.to_string()],
        _ => {
            let names: Vec<String> = (0..n).map(|_| g.fresh()).collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            g.node("Split", &[x], &refs, &[Attr::Int("axis", 1)]);
            names
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_are_protobufs() {
        let mut v = Vec::new();
        varint(&mut v, 300);
        assert_eq!(v, [0xAC, 0x02]);
        let mut f = Vec::new();
        bytes_field(&mut f, 8, b"ab");
        assert_eq!(f, [0x42, 2, b'a', b'b']);
    }
}
