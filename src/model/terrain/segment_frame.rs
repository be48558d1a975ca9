//! A segment's contact frame and what the plane model needs on it.
//!
//! The frame of segment `k` (start `s`, unit tangent `t`, outward normal `n`): a global
//! point `p` has the local coordinates `u = t . (p - s)` (along the segment, from its
//! start) and `x3 = n . (p - s)` (along the normal, negative behind the line); vectors
//! (velocities, forces) turn with `(t . v, n . v)`. Each mapping rounds (a few ulps of
//! the coordinates), so a state taken to global coordinates and back is the same state
//! only to rounding.
//!
//! The plane model (`ContactModel`) takes its slope `theta = -angle` where the parameters
//! admit it (`|theta| < pi/2`). A vertical face (`angle = +-pi/2`), or one whose angle
//! rounds to `+-pi/2`, cannot be a slope: its model gets `theta = 0` and `g = 0`, and
//! gravity `m (0, -g)` turned into the segment frame is added to the external force the
//! model is given (`SegmentContact::gravity_force`).

use super::profile::{Profile, Segment};
use crate::model::Parameters;
use crate::model::params::Quantity;

/// A segment's frame: origin, unit tangent, unit outward normal, length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentFrame {
    pub origin: [f64; 2],
    pub tangent: [f64; 2],
    pub normal: [f64; 2],
    pub length: f64,
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl SegmentFrame {
    pub fn of(segment: &Segment) -> SegmentFrame {
        SegmentFrame {
            origin: segment.start,
            tangent: segment.tangent,
            normal: segment.normal,
            length: segment.length,
        }
    }

    /// The local `(u, x3)` of the global point `p`.
    pub fn to_local(&self, p: [f64; 2]) -> [f64; 2] {
        let d = [p[0] - self.origin[0], p[1] - self.origin[1]];
        [dot(self.tangent, d), dot(self.normal, d)]
    }

    /// The global point of the local `(u, x3)`.
    pub fn to_global(&self, local: [f64; 2]) -> [f64; 2] {
        let (t, n) = (self.tangent, self.normal);
        [
            self.origin[0] + (local[0] * t[0] + local[1] * n[0]),
            self.origin[1] + (local[0] * t[1] + local[1] * n[1]),
        ]
    }

    /// A global vector (velocity, force) in the segment frame.
    pub fn vector_to_local(&self, v: [f64; 2]) -> [f64; 2] {
        [dot(self.tangent, v), dot(self.normal, v)]
    }

    /// A segment-frame vector in the global frame.
    pub fn vector_to_global(&self, v: [f64; 2]) -> [f64; 2] {
        let (t, n) = (self.tangent, self.normal);
        [v[0] * t[0] + v[1] * n[0], v[0] * t[1] + v[1] * n[1]]
    }

    /// The signed distance of `p` from the segment's line: positive on the air side.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        dot(self.normal, [p[0] - self.origin[0], p[1] - self.origin[1]])
    }
}

/// The plane model's parameters on one segment, and the part of gravity it is given as
/// an external force (zero unless the segment cannot be a slope).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentContact {
    pub params: Parameters,
    /// `m g` in the segment frame where the model's own gravity is off (a vertical
    /// face), else `(0, 0)`: added to the external force in the segment frame.
    pub gravity_force: [f64; 2],
}

impl SegmentContact {
    /// `material_params` (the base parameters with the segment's material applied, slope
    /// 0) on `segment`.
    pub fn on(material_params: &Parameters, segment: &Segment) -> SegmentContact {
        let slope = -segment.angle;
        if Quantity::Slope.admits(slope) && !segment.is_vertical() {
            return SegmentContact {
                params: Parameters {
                    slope,
                    ..*material_params
                },
                gravity_force: [0.0, 0.0],
            };
        }
        let weight = [0.0, -material_params.mass * material_params.gravity];
        SegmentContact {
            params: Parameters {
                slope: 0.0,
                gravity: 0.0,
                ..*material_params
            },
            gravity_force: SegmentFrame::of(segment).vector_to_local(weight),
        }
    }

    /// The force the model is given for a global external force `force`.
    pub fn model_force(&self, frame: &SegmentFrame, force: [f64; 2]) -> [f64; 2] {
        let local = frame.vector_to_local(force);
        [
            local[0] + self.gravity_force[0],
            local[1] + self.gravity_force[1],
        ]
    }
}

/// What a vertex is to the motion across it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexKind {
    /// The first or the last vertex: the ground ends there.
    ProfileEnd,
    /// The ground turns down (a ridge, a cliff's edge): the tangent turns clockwise.
    Convex,
    /// The two segments lie on one line.
    Straight,
    /// The ground turns up (a valley, the foot of a face): the tangent turns
    /// counter-clockwise.
    Concave,
}

/// The kind of vertex `vertex` of `profile`.
pub fn vertex_kind(profile: &Profile, vertex: usize) -> VertexKind {
    let segments = profile.segments();
    if vertex == 0 || vertex >= segments.len() {
        return VertexKind::ProfileEnd;
    }
    let (a, b) = (segments[vertex - 1].tangent, segments[vertex].tangent);
    let turn = a[0] * b[1] - a[1] * b[0];
    if turn > 0.0 {
        VertexKind::Concave
    } else if turn < 0.0 {
        VertexKind::Convex
    } else {
        VertexKind::Straight
    }
}
