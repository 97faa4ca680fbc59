//! Declaring a log's signals and writing its rows by handle, the way a Drake output port binds
//! its name to its value: a producer (the loop, a plant, a controller) declares each signal once
//! on a [`SchemaBuilder`], keeps the [`SignalId`] it gets, and writes the value through that
//! handle into the row's [`RowSink`]. Names and values never travel in two lists that must
//! agree by position; a debug build checks that every row is complete.

use super::{Schema, Signal, SignalKind};

/// Where a declared signal's value goes in every row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignalId(usize);

/// Consecutive signals declared together (the three axes of a point, a vector of estimates).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SignalRange {
    start: usize,
    len: usize,
}

impl SignalRange {
    /// The number of signals.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether it has none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// The schema being declared.
#[derive(Clone, Debug, Default)]
pub struct SchemaBuilder {
    signals: Vec<Signal>,
}

impl SchemaBuilder {
    /// An empty schema.
    pub fn new() -> Self {
        Self::default()
    }

    /// Declares one signal: its column name, unit and kind.
    pub fn declare(&mut self, name: impl Into<String>, unit: &str, kind: SignalKind) -> SignalId {
        self.signals.push(Signal::new(name, unit, kind));
        SignalId(self.signals.len() - 1)
    }

    /// Declares consecutive signals, written together by [`RowSink::write_range`].
    pub fn declare_range(&mut self, signals: impl IntoIterator<Item = Signal>) -> SignalRange {
        let start = self.signals.len();
        self.signals.extend(signals);
        SignalRange {
            start,
            len: self.signals.len() - start,
        }
    }

    /// The schema declared so far.
    pub fn finish(self) -> Schema {
        Schema {
            signals: self.signals,
        }
    }
}

/// One row being written: a value per signal of the schema, by handle. Reused for every row
/// (nothing is allocated per row).
#[derive(Clone, Debug)]
pub struct RowSink {
    values: Vec<f64>,
    #[cfg(debug_assertions)]
    written: Vec<bool>,
}

impl RowSink {
    /// A row of `schema`.
    pub fn for_schema(schema: &Schema) -> Self {
        let n = schema.signals.len();
        Self {
            values: vec![f64::NAN; n],
            #[cfg(debug_assertions)]
            written: vec![false; n],
        }
    }

    /// Starts a new row (a debug build then checks that every value is written again).
    pub fn start_row(&mut self) {
        #[cfg(debug_assertions)]
        self.written.fill(false);
    }

    /// Writes one signal's value.
    pub fn write(&mut self, id: SignalId, value: f64) {
        self.values[id.0] = value;
        #[cfg(debug_assertions)]
        {
            self.written[id.0] = true;
        }
    }

    /// Writes consecutive signals' values, in their declared order; a debug build checks that
    /// there is one value per signal.
    pub fn write_range(&mut self, range: SignalRange, values: impl IntoIterator<Item = f64>) {
        let slots = &mut self.values[range.start..range.start + range.len];
        let mut count = 0;
        for (slot, value) in slots.iter_mut().zip(values) {
            *slot = value;
            count += 1;
        }
        debug_assert_eq!(count, range.len, "a signal range got {count} of its values");
        #[cfg(debug_assertions)]
        self.written[range.start..range.start + count].fill(true);
    }

    /// Whether every signal of the row has been written since [`RowSink::start_row`] (always
    /// true in a release build, which does not track it).
    pub fn is_complete(&self) -> bool {
        #[cfg(debug_assertions)]
        return self.written.iter().all(|&w| w);
        #[cfg(not(debug_assertions))]
        true
    }

    /// The row's values, in schema order (a debug build checks that the row is complete).
    pub fn values(&self) -> &[f64] {
        debug_assert!(
            self.is_complete(),
            "a log row is incomplete: {:?}",
            self.missing()
        );
        &self.values
    }

    /// The indices of the signals not written since [`RowSink::start_row`].
    pub fn missing(&self) -> Vec<usize> {
        #[cfg(debug_assertions)]
        return (0..self.values.len())
            .filter(|&i| !self.written[i])
            .collect();
        #[cfg(not(debug_assertions))]
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::Axis;

    #[test]
    fn values_land_where_their_handles_point_whatever_the_write_order() {
        let mut b = SchemaBuilder::new();
        let t = b.declare("t", "s", SignalKind::Time);
        let ee = b.declare_range(Axis::ALL.map(|axis| {
            Signal::new(
                format!("ee_{}", axis.name()),
                "m",
                SignalKind::EndEffector { axis },
            )
        }));
        let sigma = b.declare("sigma", "1", SignalKind::Internal);
        let schema = b.finish();
        assert_eq!(schema.names(), ["t", "ee_x", "ee_y", "ee_z", "sigma"]);
        let mut row = RowSink::for_schema(&schema);
        row.start_row();
        row.write(sigma, 5.0);
        assert!(!row.is_complete() || cfg!(not(debug_assertions)));
        row.write_range(ee, [1.0, 2.0, 3.0]);
        row.write(t, 0.5);
        assert!(row.is_complete());
        assert_eq!(row.values(), [0.5, 1.0, 2.0, 3.0, 5.0]);
        row.start_row();
        if cfg!(debug_assertions) {
            assert_eq!(row.missing(), [0, 1, 2, 3, 4]);
        }
    }
}
