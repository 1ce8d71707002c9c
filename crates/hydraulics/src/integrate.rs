//! A small fixed-step integrator for standalone actuator runs.
//!
//! Classical fourth-order Runge–Kutta on a flat array state. Fixed steps make runs deterministic
//! and let the command be held exactly over each control period.

/// One RK4 step of size `h` for `ẏ = f(y, s)`, in place; s is the fraction of the step at which
/// a stage is evaluated (0, ½, ½, 1), for inputs that vary over the step.
pub fn rk4_step<const N: usize>(
    y: &mut [f64; N],
    h: f64,
    mut f: impl FnMut(&[f64; N], f64) -> [f64; N],
) {
    let shifted = |y: &[f64; N], k: &[f64; N], a: f64| {
        let mut out = *y;
        for (o, k) in out.iter_mut().zip(k) {
            *o += a * k;
        }
        out
    };
    let k1 = f(y, 0.0);
    let k2 = f(&shifted(y, &k1, 0.5 * h), 0.5);
    let k3 = f(&shifted(y, &k2, 0.5 * h), 0.5);
    let k4 = f(&shifted(y, &k3, h), 1.0);
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}
