//! A run's log: named channels of fixed width, one row per control tick, preallocated for the
//! whole run so that logging a tick allocates nothing.

/// One logged signal: `width` numbers per tick, row after row.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Name (the key in the saved npz).
    pub name: &'static str,
    /// Numbers per tick.
    pub width: usize,
    /// Row-major data, `rows × width`.
    pub data: Vec<f64>,
}

/// All channels of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// The channels, in the order they were declared.
    pub channels: Vec<Channel>,
    rows: usize,
}

impl Log {
    /// Declares channels `(name, width)` with room for `rows` ticks; `None` when that room cannot
    /// be allocated (a run too long for the machine's memory), instead of aborting the process.
    pub fn new(layout: &[(&'static str, usize)], rows: usize) -> Option<Self> {
        // The whole log at once first: each channel alone may fit where all of them do not.
        let width = layout.iter().map(|&(_, w)| w).sum::<usize>();
        Vec::<f64>::new()
            .try_reserve_exact(rows.checked_mul(width)?)
            .ok()?;
        let mut channels = Vec::with_capacity(layout.len());
        for &(name, width) in layout {
            let mut data = Vec::new();
            data.try_reserve_exact(rows.checked_mul(width)?).ok()?;
            channels.push(Channel { name, width, data });
        }
        Some(Self { channels, rows: 0 })
    }

    /// Appends `values` to channel `index`; a row may be pushed in parts.
    pub fn push(&mut self, index: usize, values: &[f64]) {
        self.channels[index].data.extend_from_slice(values);
    }

    /// Marks the end of a tick's row: every channel must hold exactly one more row.
    pub fn end_row(&mut self) {
        self.rows += 1;
        for c in &self.channels {
            debug_assert_eq!(c.data.len(), self.rows * c.width, "channel {}", c.name);
        }
    }

    /// Complete rows logged.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The channel called `name`.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// Row `row` of channel `name`.
    pub fn row(&self, name: &str, row: usize) -> Option<&[f64]> {
        self.channel(name)
            .map(|c| &c.data[row * c.width..(row + 1) * c.width])
    }
}
