//! A small fixed-step integrator for standalone actuator runs.
//!
//! Classical fourth-order Runge–Kutta on a flat array state, with the states known exactly over
//! the step (the spool's, [`crate::SpoolMotion`]) put in at its stage points. Fixed steps make runs
//! deterministic and let the command be held exactly over each control period.

/// One RK4 step of size `h` for `ẏ = f(y, s)`, in place; s is the fraction of the step at which
/// a stage is evaluated (0, ½, ½, 1), for inputs that vary over the step. `exact(y, s)` writes the
/// states known exactly into each stage point (s = ½, 1) and into the result (s = 1), in the
/// place of RK4's values.
pub fn rk4_step<const N: usize>(
    y: &mut [f64; N],
    h: f64,
    mut f: impl FnMut(&[f64; N], f64) -> [f64; N],
    exact: impl Fn(&mut [f64; N], f64),
) {
    let shifted = |y: &[f64; N], k: &[f64; N], a: f64, s: f64| {
        let mut out = *y;
        for (o, k) in out.iter_mut().zip(k) {
            *o += a * k;
        }
        exact(&mut out, s);
        out
    };
    let k1 = f(y, 0.0);
    let k2 = f(&shifted(y, &k1, 0.5 * h, 0.5), 0.5);
    let k3 = f(&shifted(y, &k2, 0.5 * h, 0.5), 0.5);
    let k4 = f(&shifted(y, &k3, h, 1.0), 1.0);
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    exact(y, 1.0);
}
