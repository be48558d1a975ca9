//! Real roots of `c + b t + h t^2` at which the polynomial changes sign, in the form
//! that avoids cancellation: `q = -(b + sign(b) sqrt(b^2 - 4 h c)) / 2`, roots `q/h` and
//! `c/q` (the textbook `(-b +- sqrt(...)) / 2h` loses the small root when `|4hc| << b^2`).

/// The sign-changing roots of `c + b t + h t^2`, ascending: none, one (linear, `h = 0`),
/// or two. A double root (discriminant zero) is a touch, not a sign change: none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SignChanges {
    None,
    /// `h = 0`, `b != 0`: the polynomial's sign at `t > root` is `sign(b)`.
    Linear(f64),
    /// `h != 0`: `[lower, upper]`; between them the sign is `-sign(h)`.
    Quadratic([f64; 2]),
}

/// The sign changes of `c + b t + h t^2`.
pub fn sign_changes(c: f64, b: f64, h: f64) -> SignChanges {
    if h == 0.0 {
        return if b == 0.0 {
            SignChanges::None
        } else {
            SignChanges::Linear(-c / b)
        };
    }
    // b^2 rounded once (fused), so that only 4hc's rounding enters near a double root.
    let discriminant = b.mul_add(b, -4.0 * h * c);
    // Negated so that a NaN (from non-finite input) gives no roots either.
    if !(discriminant > 0.0) {
        return SignChanges::None;
    }
    let q = -0.5 * (b + discriminant.sqrt().copysign(b));
    // q != 0: |q| >= sqrt(discriminant)/2 > 0.
    let (r1, r2) = (q / h, c / q);
    SignChanges::Quadratic(if r1 <= r2 { [r1, r2] } else { [r2, r1] })
}

/// The first root after `t = 0` (strictly) at which the polynomial changes sign.
pub fn first_positive_sign_change(c: f64, b: f64, h: f64) -> Option<f64> {
    match sign_changes(c, b, h) {
        SignChanges::None => None,
        SignChanges::Linear(t) => (t > 0.0).then_some(t),
        SignChanges::Quadratic([lo, hi]) => [lo, hi].into_iter().find(|&t| t > 0.0),
    }
}
