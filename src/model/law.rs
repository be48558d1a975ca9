//! The contact law's parts that the closed forms need and the parameters name: when a
//! contact ends. (Kept apart from `params` so that `formulas` does not depend on the
//! parameter table, which depends on `formulas` for its defaults.)

/// When a contact ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Separation {
    /// When `x3` returns to 0 (the paper's criterion; the force is tensile just before).
    Overlap = 1,
    /// When the normal spring-dashpot force reaches zero, never tensile (Schwager and Poeschel).
    /// While the mass is still below the surface the contact re-engages as soon as the
    /// force would be compressive again (the clamped force model), so a mass can settle.
    Force = 2,
}

impl Separation {
    /// The FMI enumeration value (1-based item index).
    pub fn code(self) -> i32 {
        self as i32
    }
    /// The variant of an FMI enumeration value, if there is one.
    pub fn from_code(code: i32) -> Option<Self> {
        [Separation::Overlap, Separation::Force]
            .into_iter()
            .find(|v| v.code() == code)
    }
}
