//! Named layouts of a task's observation and of its per-step info. A task declares its
//! observation fields in one list (the pinch task's [`crate::spec::OBSERVATION`]), from which
//! its spec builds the [`Layout`] and by which it writes the values into an [`ObsSink`]; it
//! writes its info through an [`InfoVisitor`], whose default record gives the info's names and
//! kinds. Names, slices, bounds, units and the values written come from one list each.

use serde::Serialize;

/// One observation field as a task declares it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Field {
    /// Name (a key of `observation_layout`).
    pub name: &'static str,
    /// Lower bound of every entry [unit]; observations are clipped into [low, high].
    pub low: f64,
    /// Upper bound of every entry [unit].
    pub high: f64,
    /// SI unit.
    pub unit: &'static str,
    /// What it is.
    pub doc: &'static str,
}

/// A field's place in the flat observation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FieldSpec {
    /// The field.
    #[serde(flatten)]
    pub field: Field,
    /// First index.
    pub start: usize,
    /// Number of entries.
    pub len: usize,
}

/// Receives a task's observation, field by field, in order.
pub trait ObsSink {
    /// One field and its values (SI units, before clipping).
    fn field(&mut self, field: &Field, values: &[f64]);
}

/// The ordered fields of an observation.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Layout {
    fields: Vec<FieldSpec>,
    len: usize,
}

impl Layout {
    /// Appends `field` with `len` entries.
    pub fn push(&mut self, field: Field, len: usize) {
        self.fields.push(FieldSpec { field, start: self.len, len });
        self.len += len;
    }

    /// Every field in order.
    pub fn fields(&self) -> &[FieldSpec] {
        &self.fields
    }

    /// Total length.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The field called `name`.
    pub fn get(&self, name: &str) -> Option<&FieldSpec> {
        self.fields.iter().find(|f| f.field.name == name)
    }
}

/// Writes an observation into a float32 slice, clipped into each field's bounds (compared at
/// float32 precision, as the observation space holds them).
pub struct Float32Writer<'a> {
    out: &'a mut [f32],
    at: usize,
}

impl<'a> Float32Writer<'a> {
    /// A writer filling `out` from its start.
    pub fn new(out: &'a mut [f32]) -> Self {
        Self { out, at: 0 }
    }
}

impl ObsSink for Float32Writer<'_> {
    fn field(&mut self, field: &Field, values: &[f64]) {
        let (lo, hi) = (field.low as f32 as f64, field.high as f32 as f64);
        for v in values {
            if let Some(slot) = self.out.get_mut(self.at) {
                *slot = v.clamp(lo, hi) as f32;
            }
            self.at += 1;
        }
    }
}

/// A per-step info value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InfoValue {
    /// A real number (Python `float`).
    F64(f64),
    /// A flag (Python `bool`).
    Bool(bool),
    /// A count (Python `int`).
    Int(i64),
}

impl InfoValue {
    /// As a float (flags 0/1), for flat buffers.
    pub fn as_f64(self) -> f64 {
        match self {
            Self::F64(v) => v,
            Self::Bool(b) => f64::from(u8::from(b)),
            Self::Int(i) => i as f64,
        }
    }

    /// The kind's name: `"float"`, `"bool"` or `"int"`.
    pub fn kind(self) -> &'static str {
        match self {
            Self::F64(_) => "float",
            Self::Bool(_) => "bool",
            Self::Int(_) => "int",
        }
    }
}

/// Receives a task's per-step info, entry by entry, in order.
pub trait InfoVisitor {
    /// One named entry.
    fn entry(&mut self, name: &'static str, value: InfoValue);
}

impl<F: FnMut(&'static str, InfoValue)> InfoVisitor for F {
    fn entry(&mut self, name: &'static str, value: InfoValue) {
        self(name, value)
    }
}

/// A per-step info record: the one list of its entries.
pub trait InfoRecord {
    /// Visits every entry in order.
    fn visit(&self, v: &mut dyn InfoVisitor);

    /// Names and kinds of the entries (from a default record).
    fn fields() -> Vec<(&'static str, &'static str)>
    where
        Self: Default,
    {
        let mut out = Vec::new();
        Self::default().visit(&mut |name, value: InfoValue| out.push((name, value.kind())));
        out
    }

    /// Writes the entries as floats into `out`.
    fn write_f64(&self, out: &mut [f64]) {
        let mut k = 0;
        self.visit(&mut |_, value: InfoValue| {
            if let Some(slot) = out.get_mut(k) {
                *slot = value.as_f64();
            }
            k += 1;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: Field = Field { name: "a", low: -1.0, high: 1.0, unit: "m", doc: "" };
    const B: Field = Field { name: "b", low: 0.0, high: 10.0, unit: "N", doc: "" };

    fn write(sink: &mut dyn ObsSink) {
        sink.field(&A, &[0.5, 2.0]);
        sink.field(&B, &[-3.0]);
    }

    #[test]
    fn the_layout_places_each_field_and_values_are_clipped() {
        let mut layout = Layout::default();
        layout.push(A, 2);
        layout.push(B, 1);
        assert_eq!(layout.len(), 3);
        assert_eq!((layout.get("b").unwrap().start, layout.get("b").unwrap().len), (2, 1));
        let mut out = [f32::NAN; 3];
        write(&mut Float32Writer::new(&mut out));
        assert_eq!(out, [0.5, 1.0, 0.0]);
    }
}
