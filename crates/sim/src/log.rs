//! A run's log: channels declared once (name, shape, unit, meaning), one row per control tick
//! kept (every tick, or every N-th and the last: `log.every`), preallocated for the whole run so
//! that logging a tick allocates nothing.
//!
//! A run declares its channels in a [`LogLayout`], which hands back a [`Channel`] handle per
//! declaration; the run writes and reads through the handles, and every reader outside the run
//! (Python, the saved files) finds a channel by its declared name. Each tick's row is written
//! whole, read by the run's metrics while it is pending (so that they cover every tick), and
//! then kept or dropped by [`Log::end_row`].

/// The declaration of one logged signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChannelSpec {
    /// Name: the key in the saved npz and in `Result.arrays`.
    pub name: &'static str,
    /// The numbers of one tick, as an array shape (row-major; `[]` for one number); their
    /// product is the width.
    pub shape: &'static [usize],
    /// Unit of every number ("1" for dimensionless, several joined by ", " when mixed).
    pub unit: &'static str,
    /// What it holds, in one line.
    pub description: &'static str,
}

impl ChannelSpec {
    /// Numbers per tick.
    pub const fn width(&self) -> usize {
        let mut w = 1;
        let mut k = 0;
        while k < self.shape.len() {
            w *= self.shape[k];
            k += 1;
        }
        w
    }
}

/// A declared channel of one log: where its numbers go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    index: usize,
    width: usize,
}

impl Channel {
    /// Numbers per tick.
    pub fn width(&self) -> usize {
        self.width
    }
}

/// The channels of a run, in the order declared.
#[derive(Clone, Debug, Default)]
pub struct LogLayout {
    specs: Vec<&'static ChannelSpec>,
}

impl LogLayout {
    /// An empty layout.
    pub fn new() -> Self {
        Self::default()
    }

    /// Declares `spec`; its handle writes and reads it. Names are unique within a layout.
    pub fn add(&mut self, spec: &'static ChannelSpec) -> Channel {
        assert!(
            self.specs.iter().all(|s| s.name != spec.name),
            "log channel {} declared twice",
            spec.name
        );
        self.specs.push(spec);
        Channel {
            index: self.specs.len() - 1,
            width: spec.width(),
        }
    }

    /// Declares each of `specs`, in their order; their handles, in that order.
    pub fn add_all(&mut self, specs: &[&'static ChannelSpec]) -> Vec<Channel> {
        specs.iter().map(|s| self.add(s)).collect()
    }

    /// Numbers per tick over every channel.
    pub fn width(&self) -> usize {
        self.specs.iter().map(|s| s.width()).sum()
    }
}

/// All channels of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    specs: Vec<&'static ChannelSpec>,
    data: Vec<Vec<f64>>,
    rows: usize,
    ticks: usize,
    every: usize,
    last: usize,
    /// Rows kept and then forgotten by [`Log::clear_rows`], so that a rewind knows which rows
    /// the log still holds.
    cleared: usize,
}

impl Log {
    /// The rows a log keeps of `ticks` ticks when it keeps every `every`-th (from the first) and
    /// the last.
    pub fn kept_rows(ticks: usize, every: usize) -> usize {
        if ticks == 0 {
            0
        } else {
            (ticks - 1) / every + 1 + usize::from(!(ticks - 1).is_multiple_of(every))
        }
    }

    /// The channels of `layout` for a run of `ticks` ticks that keeps every tick's row; `None`
    /// when that room cannot be allocated (a run too long for the machine's memory), instead of
    /// aborting the process.
    pub fn new(layout: LogLayout, ticks: usize) -> Option<Self> {
        Self::decimated(layout, ticks, 1)
    }

    /// As [`Log::new`], keeping the rows of every `every`-th tick (from the first) and of the
    /// last (`every` ≥ 1).
    pub fn decimated(layout: LogLayout, ticks: usize, every: usize) -> Option<Self> {
        let every = every.max(1);
        // A tick that is not kept still writes its row before dropping it: room for one more.
        let rows = Self::kept_rows(ticks, every) + usize::from(every > 1);
        // The whole log at once first: each channel alone may fit where all of them do not.
        Vec::<f64>::new()
            .try_reserve_exact(rows.checked_mul(layout.width())?)
            .ok()?;
        let mut data = Vec::with_capacity(layout.specs.len());
        for s in &layout.specs {
            let mut d = Vec::new();
            d.try_reserve_exact(rows.checked_mul(s.width())?).ok()?;
            data.push(d);
        }
        Some(Self {
            specs: layout.specs,
            data,
            rows: 0,
            ticks: 0,
            every,
            last: ticks.saturating_sub(1),
            cleared: 0,
        })
    }

    /// Appends `values` to `channel`'s pending row; a row may be written in parts.
    pub fn push(&mut self, channel: Channel, values: &[f64]) {
        self.data[channel.index].extend_from_slice(values);
    }

    /// `channel`'s pending row: what this tick wrote, before [`Log::end_row`].
    pub fn pending(&self, channel: Channel) -> &[f64] {
        let d = &self.data[channel.index];
        &d[d.len() - channel.width..]
    }

    /// Ends a tick's row (every channel must hold exactly one pending row): kept if the tick is
    /// one the log keeps, dropped otherwise.
    pub fn end_row(&mut self) {
        self.end_row_keeping(false);
    }

    /// As [`Log::end_row`], keeping the row anyway with `force` (the tick a run stopped at).
    pub fn end_row_keeping(&mut self, force: bool) {
        let keep = force || self.ticks.is_multiple_of(self.every) || self.ticks == self.last;
        self.ticks += 1;
        if keep {
            self.rows += 1;
        }
        for (s, d) in self.specs.iter().zip(self.data.iter_mut()) {
            debug_assert_eq!(
                d.len(),
                (self.rows + usize::from(!keep)) * s.width(),
                "channel {}",
                s.name
            );
            d.truncate(self.rows * s.width());
        }
    }

    /// Rows kept (since the last [`Log::clear_rows`]).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Forgets the rows kept so far (a reader has written them elsewhere: a log streamed to
    /// disk), keeping the room allocated; the ticks count on. Between ticks only.
    pub fn clear_rows(&mut self) {
        for d in &mut self.data {
            d.clear();
        }
        self.cleared += self.rows;
        self.rows = 0;
    }

    /// This log as [`Log::clear_rows`] would leave it, without copying a row or allocating
    /// room: its channels, `every` and the ticks and rows counted so far. What a run's snapshot
    /// keeps of its log.
    pub fn without_rows(&self) -> Self {
        Self {
            specs: self.specs.clone(),
            data: vec![Vec::new(); self.data.len()],
            rows: 0,
            ticks: self.ticks,
            every: self.every,
            last: self.last,
            cleared: self.cleared + self.rows,
        }
    }

    /// Takes this log to where `mark` (a [`Log::without_rows`] of a log of the same channels,
    /// `every` and length) stands: its ticks, and the rows kept up to it. The rows kept since
    /// are dropped when the log still holds them all (a rewind), so that the log is the one an
    /// uninterrupted run would have; otherwise (the log was cleared since `mark`, or `mark` is
    /// ahead of it) no row is left, as after a [`Log::clear_rows`] at `mark`. Between ticks
    /// only; the room allocated stays. Returns whether the rows were kept; `None`, changing
    /// nothing, when `mark` is of another log.
    pub fn rewind(&mut self, mark: &Log) -> Option<bool> {
        let same = self.specs.len() == mark.specs.len()
            && self.specs.iter().zip(&mark.specs).all(|(a, b)| a == b)
            && (self.every, self.last) == (mark.every, mark.last);
        if !same {
            return None;
        }
        let kept = mark.cleared + mark.rows;
        let rows = kept
            .checked_sub(self.cleared)
            .filter(|&r| r <= self.rows && mark.ticks <= self.ticks);
        for (s, d) in self.specs.iter().zip(self.data.iter_mut()) {
            d.truncate(rows.unwrap_or(0) * s.width());
        }
        self.rows = rows.unwrap_or(0);
        self.cleared = kept - self.rows;
        self.ticks = mark.ticks;
        Some(rows.is_some())
    }

    /// Sets the counts of a log that holds no row (a snapshot's): `ticks` logged, `kept` rows
    /// kept before (written elsewhere).
    pub(crate) fn set_counts(&mut self, ticks: usize, kept: usize) {
        self.clear_rows();
        self.ticks = ticks;
        self.cleared = kept;
    }

    /// Rows kept since the log's start, those [`Log::clear_rows`] forgot among them: where a
    /// streamed log's next row goes in the whole run's.
    pub fn rows_kept_total(&self) -> usize {
        self.cleared + self.rows
    }

    /// Ticks logged (kept or not).
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// Every how many ticks a row is kept (besides the last).
    pub fn every(&self) -> usize {
        self.every
    }

    /// Every row of `channel`, row after row (`rows × width` numbers).
    pub fn series(&self, channel: Channel) -> &[f64] {
        &self.data[channel.index]
    }

    /// Row `row` of the channel called `name`, for readers outside the run that declared it.
    pub fn row_by_name(&self, name: &str, row: usize) -> Option<&[f64]> {
        let (spec, data) = self.find(name)?;
        let w = spec.width();
        data.get(row * w..(row + 1) * w)
    }

    /// The declarations and data of every channel, in the order declared.
    pub fn channels(&self) -> impl Iterator<Item = (&'static ChannelSpec, &[f64])> {
        self.specs
            .iter()
            .copied()
            .zip(self.data.iter().map(Vec::as_slice))
    }

    /// The declaration and data of the channel called `name`.
    pub fn find(&self, name: &str) -> Option<(&'static ChannelSpec, &[f64])> {
        self.channels().find(|(s, _)| s.name == name)
    }
}

/// Declares channels once: `field: "name", [shape], "unit", "description";` per channel of the
/// run or controller's own, `field = path::TO::SPEC;` per channel declared elsewhere (the
/// [`shared`] ones), in the order logged. `[]` is the shape of one number per tick. Expands to a
/// module `channel` of their [`ChannelSpec`]s, `CHANNELS`, the list in order, and a
/// `pub(crate)` struct `Channels` of their handles, built by `Channels::of` from the handles
/// [`LogLayout::add_all`] gave for `CHANNELS`.
macro_rules! declare_channels {
    (@munch [$($item:item)*] [$($field:ident)*]) => {
        /// The channels declared here, in the order logged.
        pub mod channel {
            $($item)*
        }

        /// Handles of [`channel`] in one run's log.
        #[derive(Clone, Copy, Debug)]
        pub(crate) struct Channels {
            $(pub(crate) $field: $crate::log::Channel,)*
        }

        impl Channels {
            /// The handles of [`CHANNELS`], in their order (as [`LogLayout::add_all`] returns
            /// them).
            ///
            /// [`LogLayout::add_all`]: $crate::log::LogLayout::add_all
            pub(crate) fn of(handles: &[$crate::log::Channel]) -> Self {
                assert_eq!(handles.len(), CHANNELS.len(), "a handle per declared channel");
                let mut next = handles.iter().copied();
                // Struct fields are evaluated in the order written: the order of CHANNELS.
                Self {
                    $($field: next.next().expect("counted"),)*
                }
            }
        }

        /// Every channel of [`channel`], in the order logged.
        pub const CHANNELS: &[&$crate::log::ChannelSpec] = &[$(&channel::$field),*];
    };
    (@munch [$($item:item)*] [$($field:ident)*]
        $new:ident: $name:literal, [$($dim:literal),*], $unit:literal, $description:literal;
        $($rest:tt)*
    ) => {
        $crate::log::declare_channels! {
            @munch [
                $($item)*
                #[doc = $description]
                #[allow(non_upper_case_globals)]
                pub const $new: $crate::log::ChannelSpec = $crate::log::ChannelSpec {
                    name: $name,
                    shape: &[$($dim),*],
                    unit: $unit,
                    description: $description,
                };
            ]
            [$($field)* $new]
            $($rest)*
        }
    };
    (@munch [$($item:item)*] [$($field:ident)*] $new:ident = $spec:path; $($rest:tt)*) => {
        $crate::log::declare_channels! {
            @munch [$($item)* pub use $spec as $new;] [$($field)* $new] $($rest)*
        }
    };
    ($($entries:tt)+) => {
        $crate::log::declare_channels! { @munch [] [] $($entries)+ }
    };
}

pub(crate) use declare_channels;

/// Declares the shared channels: those of the whole run, then (`per_arm`) those of each arm,
/// which become one arm's ([`shared::one_arm`]) and both arms' ([`shared::two_arms`], arm 1
/// then arm 2) from the same line.
macro_rules! declare_shared_channels {
    (
        whole_run {
            $($field:ident: $name:literal, [$($dim:literal),*], $unit:literal, $description:literal;)+
        }
        per_arm {
            $($arm_field:ident: $arm_name:literal, [$($arm_dim:literal),*], $arm_unit:literal,
                $arm_description:literal;)+
        }
    ) => {
        $(
            #[doc = $description]
            pub const $field: ChannelSpec = ChannelSpec {
                name: $name,
                shape: &[$($dim),*],
                unit: $unit,
                description: $description,
            };
        )+

        /// The per-arm channels of a single-arm run.
        pub mod one_arm {
            use super::ChannelSpec;
            $(
                #[doc = $arm_description]
                pub const $arm_field: ChannelSpec = ChannelSpec {
                    name: $arm_name,
                    shape: &[$($arm_dim),*],
                    unit: $arm_unit,
                    description: $arm_description,
                };
            )+
        }

        /// The per-arm channels of a dual-arm run: one arm's shape with the arms in front.
        pub mod two_arms {
            use super::ChannelSpec;
            $(
                #[doc = concat!($arm_description, " Arm 1, then arm 2.")]
                pub const $arm_field: ChannelSpec = ChannelSpec {
                    name: $arm_name,
                    shape: &[2, $($arm_dim),*],
                    unit: $arm_unit,
                    description: concat!($arm_description, " Arm 1, then arm 2."),
                };
            )+
        }
    };
}

/// The channels the single- and dual-arm runs both log, declared once, so that a reader finds
/// one meaning under one name whichever run wrote it.
pub mod shared {
    use super::ChannelSpec;

    declare_shared_channels! {
        whole_run {
            TIME: "time", [], "s", "Simulated time at the start of the period.";
            POSITION_ERROR: "position_error", [3], "m", "x_d − x of what the path moves (a single arm's flange, or {O}), world axes, from the true pose.";
            ORIENTATION_ERROR: "orientation_error_deg", [3], "deg", "Rotation vector of R_d Rᵀ of what the path moves (a single arm's flange, or {O}), world axes, from the true pose.";
        }
        per_arm {
            JOINT_ANGLES: "joint_angles", [7], "rad", "The true joint angles q.";
            DESIRED_JOINT_ANGLES: "desired_joint_angles", [7], "rad", "q_d of the joint reference.";
            STROKES: "strokes", [7], "m, rad", "Measured strokes (cylinders, m) and vane angles (rad).";
            PRESSURES: "pressures", [7, 2], "Pa", "Measured chamber pressures (p_a, p_b) per joint.";
            VALVE_COMMANDS: "valve_commands", [7], "1", "Valve commands after the clip to the valve's range.";
            VALVE_COMMANDS_UNSATURATED: "valve_commands_unsaturated", [7], "1", "Valve commands before the clip.";
            REFERENCE_RESIDUAL: "reference_residual", [], "1", "The joint reference's residual (IK task error norm).";
            SENSOR_FLAGS: "sensor_flags", [7], "1", "The sensor monitor's flag per joint: 0 readings consistent, 1 encoder replaced by the angle its stroke implies, 2 stroke replaced by the one its encoder implies, 3 (4) chamber A's (B's) pressure replaced by the one the required force implies, 5 valve passing less than its model and its flow coefficients rescaled to the chambers' flows; an angle's flag shown before a pressure's, a reading's before the valve's (logged while monitor.enabled).";
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: ChannelSpec = ChannelSpec {
        name: "a",
        shape: &[2, 3],
        unit: "m",
        description: "test",
    };
    const B: ChannelSpec = ChannelSpec {
        name: "b",
        shape: &[1],
        unit: "s",
        description: "test",
    };

    mod declared {
        crate::log::declare_channels! {
            time = crate::log::shared::TIME;
            c: "c", [2, 3], "m", "test";
            gap: "gap", [], "m", "test";
        }
    }

    #[test]
    fn declared_channels_take_their_handles_in_the_order_declared() {
        assert_eq!(
            declared::CHANNELS
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>(),
            ["time", "c", "gap"]
        );
        assert_eq!(*declared::CHANNELS[0], shared::TIME);
        assert_eq!(declared::channel::gap.width(), 1);
        let mut layout = LogLayout::new();
        // Another channel first, so that a handle taken by position would miss.
        let other = layout.add(&B);
        let channels = declared::Channels::of(&layout.add_all(declared::CHANNELS));
        assert_eq!(layout.width(), 1 + 1 + 6 + 1);
        let mut log = Log::new(layout, 1).unwrap();
        log.push(other, &[-1.0]);
        log.push(channels.gap, &[9.0]);
        log.push(channels.c, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        log.push(channels.time, &[0.5]);
        log.end_row();
        assert_eq!(log.find("time").unwrap().1, [0.5]);
        assert_eq!(log.find("b").unwrap().1, [-1.0]);
        assert_eq!(log.find("c").unwrap().1, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(log.find("gap").unwrap().1, [9.0]);
    }

    #[test]
    fn both_arms_channels_put_the_arms_in_front_of_one_arms_shape() {
        use shared::{one_arm, two_arms};
        for (one, two) in [
            (one_arm::PRESSURES, two_arms::PRESSURES),
            (one_arm::REFERENCE_RESIDUAL, two_arms::REFERENCE_RESIDUAL),
            (one_arm::JOINT_ANGLES, two_arms::JOINT_ANGLES),
            (one_arm::SENSOR_FLAGS, two_arms::SENSOR_FLAGS),
        ] {
            assert_eq!((one.name, one.unit), (two.name, two.unit));
            assert_eq!(two.shape[0], 2);
            assert_eq!(&two.shape[1..], one.shape, "{}", one.name);
            assert_eq!(two.width(), 2 * one.width());
        }
        assert_eq!(two_arms::REFERENCE_RESIDUAL.shape, [2]);
        assert_eq!(shared::TIME.shape, [0usize; 0]);
    }

    #[test]
    fn handles_write_and_read_their_own_channel() {
        let mut layout = LogLayout::new();
        let (a, b) = (layout.add(&A), layout.add(&B));
        assert_eq!((a.width(), b.width(), layout.width()), (6, 1, 7));
        let mut log = Log::new(layout, 2).unwrap();
        for k in 0..2 {
            let x = k as f64;
            log.push(b, &[x]);
            log.push(a, &[x, x + 1.0, x + 2.0]);
            log.push(a, &[x + 3.0, x + 4.0, x + 5.0]);
            log.end_row();
        }
        assert_eq!(log.rows(), 2);
        assert_eq!(log.series(b), [0.0, 1.0]);
        assert_eq!(log.series(a)[6..], [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(log.find("b").unwrap().1, [0.0, 1.0]);
        assert!(log.find("c").is_none());
    }

    #[test]
    fn a_decimated_log_keeps_every_nth_row_and_the_last_and_reads_each_pending_row() {
        for (ticks, every) in [(10, 3), (9, 3), (1, 5), (7, 1), (12, 12)] {
            let mut layout = LogLayout::new();
            let b = layout.add(&B);
            let mut log = Log::decimated(layout, ticks, every).unwrap();
            for k in 0..ticks {
                log.push(b, &[k as f64]);
                assert_eq!(log.pending(b), [k as f64]);
                log.end_row();
            }
            let expected: Vec<f64> = (0..ticks)
                .filter(|k| k % every == 0 || *k == ticks - 1)
                .map(|k| k as f64)
                .collect();
            assert_eq!(log.series(b), expected, "{ticks} ticks every {every}");
            assert_eq!((log.rows(), log.ticks()), (expected.len(), ticks));
            assert_eq!(Log::kept_rows(ticks, every), expected.len());
        }
    }

    #[test]
    fn cleared_rows_make_room_for_the_next_and_the_ticks_count_on() {
        let mut layout = LogLayout::new();
        let b = layout.add(&B);
        let mut log = Log::decimated(layout, 10, 2).unwrap();
        let mut streamed = Vec::new();
        for k in 0..10 {
            log.push(b, &[k as f64]);
            log.end_row();
            if k % 3 == 2 {
                streamed.extend_from_slice(log.series(b));
                log.clear_rows();
            }
        }
        streamed.extend_from_slice(log.series(b));
        assert_eq!(streamed, [0.0, 2.0, 4.0, 6.0, 8.0, 9.0]);
        assert_eq!(log.ticks(), 10);
    }

    #[test]
    #[should_panic(expected = "declared twice")]
    fn a_name_is_declared_once() {
        let mut layout = LogLayout::new();
        layout.add(&A);
        layout.add(&A);
    }

    #[test]
    fn a_log_too_large_to_allocate_is_refused() {
        let mut layout = LogLayout::new();
        layout.add(&A);
        assert!(Log::new(layout, usize::MAX / 2).is_none());
    }
}
