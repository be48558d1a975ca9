//! Stepping allocates nothing: a counting global allocator around every `advance`.
//! Only the test's own thread is counted (the harness's threads allocate as they like).
//! Covers fmi2DoStep and fmi3DoStep.

use point_mass_impact::model::*;
use std::alloc::{GlobalAlloc, Layout, System};

struct Counting;
thread_local! {
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Per thread, so that tests running side by side do not see each other's.
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn count() {
    if COUNTED.with(|c| c.get()) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    COUNTED.with(|c| c.set(true));
    // The counter works: an allocation on this thread is seen.
    let before = allocations();
    drop(std::hint::black_box(Box::new(1u64)));
    assert!(allocations() > before, "the counting allocator counts");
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
            normal_damping: NormalDamping::Eq1,
            ..base
        },
        Parameters {
            separation: Separation::Force,
            normal_restitution: 0.5,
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
        // Steeper than the friction angle: an accelerating slide, whose proof is carried.
        Parameters { slope: 0.6, ..base },
    ];
    let mut events = 0usize;
    let mut phases = [false; 4];
    let mut carried_slip = false;
    for p in variants {
        let mut m = ContactModel::new(p, [0.0, 0.02], [3.0, -2.0]).unwrap();
        for i in 0..3000 {
            let h = if i % 7 == 0 { 0.01 } else { 1e-4 };
            let before = allocations();
            m.advance(h, [1.0, -2.0], &mut |_| events += 1).unwrap();
            let after = allocations();
            assert_eq!(after, before, "advance allocated ({p:?}, step {i})");
            phases[m.state().phase as usize] = true;
            carried_slip |= exact::slip_proof(&m).remaining > 0;
        }
    }
    assert!(events > 10);
    assert!(carried_slip, "a slip proof was carried while counting");
    assert!(
        phases[0] && phases[1] && phases[2],
        "flight, stick and slip visited: {phases:?}"
    );

    // Through the C ABI: fmi2SetReal of an input, fmi2DoStep and fmi2GetReal in a loop,
    // with event logging on (messages are formatted into a fixed buffer).
    use point_mass_impact::fmi::ffi::*;
    let cb = testing::callbacks(
        point_mass_impact::fmi::ffi::testing::discard,
        std::ptr::null_mut(),
    );
    let guid = std::ffi::CString::new(point_mass_impact::fmi::description::guid()).unwrap();
    let mut logged_steps = 0;
    unsafe {
        let c = fmi2Instantiate(
            c"noalloc".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            1,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        let setup = [9u32, 8, 21];
        assert_eq!(
            fmi2SetReal(c, setup.as_ptr(), 3, [9.81, 0.4, 0.01].as_ptr()),
            0
        );
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let outputs = [20u32, 21, 22, 23, 42];
        let mut out = [0.0; 5];
        let mut impacts = 0;
        for k in 0..2000 {
            let before = allocations();
            assert_eq!(fmi2SetReal(c, &30, 1, &((k % 5) as f64)), 0);
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), 0);
            assert_eq!(fmi2GetReal(c, outputs.as_ptr(), 5, out.as_mut_ptr()), 0);
            assert_eq!(fmi2GetInteger(c, &48, 1, &mut impacts), 0);
            assert_eq!(allocations(), before, "the FMI step allocated at step {k}");
            logged_steps += 1;
        }
        assert!(
            impacts >= 1,
            "events happened (and were logged) while counting"
        );
        fmi2FreeInstance(c);
    }
    assert_eq!(logged_steps, 2000);
}

/// FMI 3.0: fmi3DoStep with early return, event mode and intermediateUpdate, logging on,
/// allocates nothing either (the event-mode round trip included).
#[test]
fn fmi3_stepping_allocates_nothing() {
    use point_mass_impact::fmi::ffi3::*;
    unsafe extern "C" fn update(
        _: *mut std::ffi::c_void,
        _: f64,
        _: u8,
        _: u8,
        _: u8,
        _: u8,
        requested: *mut u8,
        _: *mut f64,
    ) {
        unsafe { *requested = 0 };
    }
    extern "C" fn log(
        _: *mut std::ffi::c_void,
        _: std::ffi::c_int,
        _: *const std::ffi::c_char,
        _: *const std::ffi::c_char,
    ) {
    }
    COUNTED.with(|c| c.set(true));
    let token = std::ffi::CString::new(point_mass_impact::fmi::description::guid()).unwrap();
    let mut early_returns = 0;
    for (event_mode, early) in [(false, false), (true, true), (false, true)] {
        unsafe {
            let c = fmi3InstantiateCoSimulation(
                c"noalloc3".as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                0,
                1,
                u8::from(event_mode),
                u8::from(early),
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(log),
                Some(update),
            );
            assert!(!c.is_null());
            assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), 0);
            let setup = [9u32, 8, 21];
            assert_eq!(
                fmi3SetFloat64(c, setup.as_ptr(), 3, [9.81, 0.4, 0.01].as_ptr(), 3),
                0
            );
            assert_eq!(fmi3ExitInitializationMode(c), 0);
            if event_mode {
                assert_eq!(fmi3EnterStepMode(c), 0);
            }
            let outputs = [20u32, 21, 22, 23, 42];
            let mut out = [0.0; 5];
            let mut t = 0.0;
            for k in 0..2000 {
                let before = allocations();
                assert_eq!(fmi3SetFloat64(c, &30, 1, &((k % 5) as f64), 1), 0);
                let (mut needed, mut terminate, mut early_return, mut last) = (0, 0, 0, 0.0);
                assert_eq!(
                    fmi3DoStep(
                        c,
                        t,
                        1e-3,
                        1,
                        &mut needed,
                        &mut terminate,
                        &mut early_return,
                        &mut last
                    ),
                    0
                );
                if needed == 1 {
                    let (mut a, mut b, mut d, mut e, mut f, mut g) = (0, 0, 0, 0, 0, 0.0);
                    assert_eq!(fmi3EnterEventMode(c), 0);
                    assert_eq!(
                        fmi3UpdateDiscreteStates(c, &mut a, &mut b, &mut d, &mut e, &mut f, &mut g),
                        0
                    );
                    assert_eq!(fmi3EnterStepMode(c), 0);
                }
                early_returns += usize::from(early_return);
                t = last;
                assert_eq!(
                    fmi3GetFloat64(c, outputs.as_ptr(), 5, out.as_mut_ptr(), 5),
                    0
                );
                assert_eq!(
                    allocations(),
                    before,
                    "fmi3DoStep allocated at step {k} (event mode {event_mode}, early return {early})"
                );
            }
            fmi3FreeInstance(c);
        }
    }
    assert!(early_returns >= 2, "early returns happened while counting");
}
