//! A run's whole state as exact bits, to save it and load it onto a run built anew from the same
//! scenario: every crate that keeps state visits it through one [`BitsVisitor`], in a fixed
//! order, each value a named 64-bit word (a float as its bits, so that a load restores it bit
//! for bit, NaN and −0 included).
//!
//! A visit both reads and writes: a visitor that saves leaves each word as it is, one that loads
//! replaces it. What a component computes from its state (a cache, a derived matrix) is not
//! visited; the component computes it again after the visit.

/// Sees every value that decides a component's future beyond what its construction gives it.
pub trait BitsVisitor {
    /// One value as a 64-bit word; `name` builds its name only when asked.
    fn word(&mut self, name: &dyn Fn() -> String, word: &mut u64);
}

/// Visits a float as its bits.
pub fn visit_f64(v: &mut dyn BitsVisitor, name: &dyn Fn() -> String, x: &mut f64) {
    let mut w = x.to_bits();
    v.word(name, &mut w);
    *x = f64::from_bits(w);
}

/// Visits `values` as `name[k]`, k from 0.
pub fn visit_f64s(v: &mut dyn BitsVisitor, name: &dyn Fn() -> String, values: &mut [f64]) {
    for (k, x) in values.iter_mut().enumerate() {
        visit_f64(v, &|| format!("{}[{k}]", name()), x);
    }
}

/// Visits a count.
pub fn visit_count(v: &mut dyn BitsVisitor, name: &dyn Fn() -> String, n: &mut usize) {
    let mut w = *n as u64;
    v.word(name, &mut w);
    *n = w as usize;
}

/// Visits a flag as 0 or 1 (any other word reads as set).
pub fn visit_flag(v: &mut dyn BitsVisitor, name: &dyn Fn() -> String, flag: &mut bool) {
    let mut w = u64::from(*flag);
    v.word(name, &mut w);
    *flag = w != 0;
}

/// Visits an optional value as a flag `name.some` and, when set, the value's words; a load
/// that sets the flag starts from `T::default()` for the visit to fill.
pub fn visit_option<T: Default>(
    v: &mut dyn BitsVisitor,
    name: &dyn Fn() -> String,
    value: &mut Option<T>,
    visit: impl FnOnce(&mut dyn BitsVisitor, &mut T),
) {
    let mut some = value.is_some();
    visit_flag(v, &|| format!("{}.some", name()), &mut some);
    if !some {
        *value = None;
        return;
    }
    visit(v, value.get_or_insert_with(T::default));
}
