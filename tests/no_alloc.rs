//! Stepping allocates nothing: a counting global allocator around every `advance`.
//! (One test in this binary, so no other thread allocates while it counts.)

use point_mass_impact::model::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    let base = Parameters {
        gravity: 9.81,
        slope: 0.3,
        friction_angle: 0.4,
        ..Parameters::default()
    };
    let variants = [
        base,
        Parameters {
            separation: Separation::Force,
            ..base
        },
        Parameters {
            tangential_damping: TangentialDamping::RigidBodyPerImpact,
            ..base
        },
        Parameters {
            integrator: Integrator::CentralDifference,
            ..base
        },
        Parameters {
            friction_angle: std::f64::consts::FRAC_PI_2,
            gravity: 0.0,
            ..base
        },
    ];
    let mut events = 0usize;
    let mut phases = [false; 4];
    for p in variants {
        let mut m = ContactModel::new(p, [0.0, 0.02], [3.0, -2.0]).unwrap();
        for i in 0..3000 {
            let h = if i % 7 == 0 { 0.01 } else { 1e-4 };
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            m.advance(h, [1.0, -2.0], &mut |_| events += 1).unwrap();
            let after = ALLOCATIONS.load(Ordering::SeqCst);
            assert_eq!(after, before, "advance allocated ({p:?}, step {i})");
            phases[m.state().phase as usize] = true;
        }
    }
    assert!(events > 10);
    assert!(
        phases[0] && phases[1] && phases[2],
        "flight, stick and slip visited: {phases:?}"
    );
}
