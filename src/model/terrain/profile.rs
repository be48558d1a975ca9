//! The validated profile: a polyline of vertices `(x, z)` in the global frame (`z` up,
//! gravity along `-z`), `x` never decreasing, each segment with its frame and material.
//!
//! Vertical cliff faces are supported: two consecutive vertices with equal `x` and
//! different `z` make a vertical segment. Several vertices at one `x` are allowed as long
//! as their `z` runs one way (a face split into materials); a face that folds back on
//! itself (down then up at the same `x`) is refused, as are overhangs (`x` decreasing).

use std::fmt;

/// One straight piece of the profile, from `start` to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub start: [f64; 2],
    pub end: [f64; 2],
    /// Unit vector from `start` to `end`.
    pub tangent: [f64; 2],
    /// Unit outward normal, the tangent turned by +90 degrees: `(-t_z, t_x)`. It points
    /// into the air: up on a slope, toward lower `x` on a face rising with `x`.
    pub normal: [f64; 2],
    pub length: f64,
    /// The tangent's inclination `atan2(t_z, t_x)` in [-pi/2, pi/2]: negative where the
    /// ground falls with `x`. The contact model's slope `theta` (x1 downhill positive,
    /// x1 along +x) is `-angle`.
    pub angle: f64,
    /// Index of the segment's material in the terrain's material list.
    pub material: usize,
}

impl Segment {
    fn between(start: [f64; 2], end: [f64; 2], material: usize) -> Segment {
        let (dx, dz) = (end[0] - start[0], end[1] - start[1]);
        let length = dx.hypot(dz);
        let tangent = [dx / length, dz / length];
        Segment {
            start,
            end,
            tangent,
            normal: [-tangent[1], tangent[0]],
            length,
            angle: dz.atan2(dx),
            material,
        }
    }

    /// Whether the segment is a vertical face (equal `x` at both ends).
    pub fn is_vertical(&self) -> bool {
        self.start[0] == self.end[0]
    }
}

/// What is wrong with a list of vertices; `vertex` is a 0-based index into it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProfileError {
    TooFewVertices {
        count: usize,
    },
    NotFinite {
        vertex: usize,
        axis: Axis,
    },
    XDecreasing {
        vertex: usize,
    },
    ZeroLength {
        vertex: usize,
    },
    FaceFoldsBack {
        vertex: usize,
    },
    /// The segment ending at `vertex` has no finite length or frame: a coordinate
    /// difference overflows (`1e308 - -1e308`); `axis` is the coordinate that does.
    SegmentNotFinite {
        vertex: usize,
        axis: Axis,
    },
    /// `materials` does not hold one material a segment.
    MaterialCount {
        materials: usize,
        segments: usize,
    },
}

/// Which coordinate of a vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Z,
}

impl fmt::Display for ProfileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProfileError::TooFewVertices { count } => {
                let vertices = if *count == 1 { "vertex" } else { "vertices" };
                write!(f, "the profile has {count} {vertices}; allowed: at least 2")
            }
            ProfileError::NotFinite { .. } => {
                write!(f, "not a finite number; allowed (-inf, inf)")
            }
            ProfileError::XDecreasing { .. } => write!(
                f,
                "x decreases (an overhang); allowed: x >= the previous vertex's x"
            ),
            ProfileError::ZeroLength { .. } => write!(
                f,
                "the same point as the previous vertex (a zero-length segment); allowed: a different (x, z)"
            ),
            ProfileError::FaceFoldsBack { .. } => write!(
                f,
                "the vertical face at this x turns back on itself; allowed: z running one way along a face"
            ),
            ProfileError::SegmentNotFinite { axis, .. } => {
                let name = if *axis == Axis::X { "x" } else { "z" };
                write!(
                    f,
                    "the segment from the previous vertex has no finite length ({name} minus the previous {name} overflows); \
                     allowed: coordinates whose differences are finite, e.g. |x|, |z| below 1e150"
                )
            }
            ProfileError::MaterialCount {
                materials,
                segments,
            } => write!(
                f,
                "{materials} materials given for {segments} segments; allowed: one material a segment"
            ),
        }
    }
}

impl std::error::Error for ProfileError {}

/// The polyline with its segments; built only through `Profile::new`, so always valid.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    vertices: Vec<[f64; 2]>,
    segments: Vec<Segment>,
}

impl Profile {
    /// The profile through `vertices`, `materials[i]` being the material of the segment
    /// from vertex `i` to `i + 1` (`materials.len() == vertices.len() - 1`).
    pub fn new(vertices: Vec<[f64; 2]>, materials: &[usize]) -> Result<Profile, ProfileError> {
        check_vertices(&vertices)?;
        let segments = vertices.len() - 1;
        if materials.len() != segments {
            return Err(ProfileError::MaterialCount {
                materials: materials.len(),
                segments,
            });
        }
        let segments = vertices
            .windows(2)
            .zip(materials)
            .map(|(w, &m)| Segment::between(w[0], w[1], m))
            .collect();
        Ok(Profile { vertices, segments })
    }

    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The ground's height at `x`: on a vertical face (and at a vertex) the highest `z`
    /// at that `x`, the surface seen from above; `None` outside the profile's `x` range.
    pub fn ground_height(&self, x: f64) -> Option<f64> {
        let v = &self.vertices;
        if !(x >= v[0][0] && x <= v[v.len() - 1][0]) {
            return None;
        }
        // First vertex with x_i >= x (x is non-decreasing).
        let i = v.partition_point(|p| p[0] < x);
        if v[i][0] == x {
            let at_x = v[i..].iter().take_while(|p| p[0] == x);
            return at_x.map(|p| p[1]).reduce(f64::max);
        }
        let (a, b) = (v[i - 1], v[i]);
        Some(a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1]))
    }
}

/// Every check of `Profile::new` on the vertices alone: at least two, finite, `x` never
/// decreasing, no zero-length segment, no face folding back, every segment's length and
/// frame finite.
pub fn check_vertices(vertices: &[[f64; 2]]) -> Result<(), ProfileError> {
    if vertices.len() < 2 {
        return Err(ProfileError::TooFewVertices {
            count: vertices.len(),
        });
    }
    for (vertex, p) in vertices.iter().enumerate() {
        for (axis, v) in [(Axis::X, p[0]), (Axis::Z, p[1])] {
            if !v.is_finite() {
                return Err(ProfileError::NotFinite { vertex, axis });
            }
        }
    }
    (1..vertices.len()).try_for_each(|vertex| check_step(vertices, vertex))
}

/// The checks between vertex `i - 1` and vertex `i`.
fn check_step(v: &[[f64; 2]], i: usize) -> Result<(), ProfileError> {
    let (a, b) = (v[i - 1], v[i]);
    if b[0] < a[0] {
        return Err(ProfileError::XDecreasing { vertex: i });
    }
    if b == a {
        return Err(ProfileError::ZeroLength { vertex: i });
    }
    let folds = i >= 2 && {
        let before = v[i - 2];
        before[0] == a[0] && a[0] == b[0] && (a[1] - before[1]).signum() != (b[1] - a[1]).signum()
    };
    if folds {
        return Err(ProfileError::FaceFoldsBack { vertex: i });
    }
    let s = Segment::between(a, b, 0);
    let frame = [s.length, s.tangent[0], s.tangent[1], s.angle];
    if !frame.iter().all(|v| v.is_finite()) {
        let axis = if (b[0] - a[0]).is_finite() {
            Axis::Z
        } else {
            Axis::X
        };
        return Err(ProfileError::SegmentNotFinite { vertex: i, axis });
    }
    Ok(())
}
