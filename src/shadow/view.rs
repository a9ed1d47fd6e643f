//! Orthographic view along the flow: a basis `(e1, e2)` of the plane normal to `u`, and the
//! upstream distance `w = −u·p` (larger is further upstream).

use glam::DVec3;

/// The view of an observer far upstream looking along the gas direction `u` (body frame).
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Gas direction (unit).
    pub u: DVec3,
    /// First in-plane axis.
    pub e1: DVec3,
    /// Second in-plane axis (`u × e1` from [`View::new`]).
    pub e2: DVec3,
}

impl View {
    /// The view along `u` (unit, body frame).
    pub fn new(u: DVec3) -> Self {
        let e1 = u.any_orthonormal_vector();
        Self {
            u,
            e1,
            e2: u.cross(e1),
        }
    }

    /// In-plane coordinates \[m\].
    #[inline]
    pub fn project(&self, p: DVec3) -> [f64; 2] {
        [p.dot(self.e1), p.dot(self.e2)]
    }

    /// Upstream distance `−u·p` \[m\].
    #[inline]
    pub fn upstream(&self, p: DVec3) -> f64 {
        -p.dot(self.u)
    }
}
