//! The dynamics algorithms allocate nothing once the workspace exists: a counting global
//! allocator watches every call on the case study.

mod common;

use flextraj_dynamics::algorithms::*;
use flextraj_dynamics::{Motion, Workspace};
use nalgebra::Vector3;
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

/// One algorithm call on the workspace.
type Call<'a> = dyn FnMut(&mut Workspace) + 'a;

/// Allocations made by `f`.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn algorithms_do_not_allocate() {
    let model = common::with_gravity(&common::case_study(), Vector3::new(0.0, 0.0, -9.81));
    let mut ws = Workspace::new(&model);
    let q = common::Q_B;
    let qd = [0.05, -0.03, 0.04, 0.02, -0.05, 0.03, 0.06];
    let qdd = [0.1, -0.2, 0.15, 0.05, -0.1, 0.2, 0.3];
    let tau = [5.0, -3.0, 2.0, 4.0, -1.0, 1.5, 0.5];
    let v_b = Motion::new(
        Vector3::new(0.001, -0.002, 0.0005),
        Vector3::new(0.01, 0.0, -0.005),
    );
    let calls: [(&str, &mut Call); 13] = [
        ("rnea", &mut |ws| {
            assert!(rnea(&model, ws, &q, &qd, &qdd).is_ok())
        }),
        ("crba", &mut |ws| assert!(crba(&model, ws, &q).is_ok())),
        ("forward_dynamics", &mut |ws| {
            assert!(forward_dynamics(&model, ws, &q, &qd, &tau).is_ok())
        }),
        ("forward_kinematics", &mut |ws| {
            assert!(forward_kinematics(&model, ws, &q).is_ok())
        }),
        ("payload_com_jacobian", &mut |ws| {
            assert!(payload_com_jacobian(&model, ws, &q).is_ok())
        }),
        ("floating_mass_matrix", &mut |ws| {
            assert!(floating_mass_matrix(&model, ws, &q).is_ok())
        }),
        ("floating_rnea", &mut |ws| {
            assert!(floating_rnea(&model, ws, &q, &qd, &qdd, &v_b, &Motion::zero()).is_ok())
        }),
        ("hold_wrench", &mut |ws| {
            assert!(hold_wrench(&model, ws, &q, &qd, &qdd).is_ok())
        }),
        ("free_forward_dynamics", &mut |ws| {
            assert!(free_forward_dynamics(&model, ws, &q, &qd, &tau, &v_b).is_ok())
        }),
        ("free_inverse_dynamics_zero_momentum", &mut |ws| {
            assert!(free_inverse_dynamics_zero_momentum(&model, ws, &q, &qd, &qdd).is_ok())
        }),
        ("momentum", &mut |ws| {
            assert!(momentum(&model, ws, &q, &qd, &v_b).is_ok())
        }),
        ("kinetic_energy", &mut |ws| {
            assert!(kinetic_energy(&model, ws, &q, &qd, &v_b).is_ok())
        }),
        ("frame_jacobian", &mut |ws| {
            assert!(
                frame_jacobian(&model, ws, &q, 3, &flextraj_dynamics::Transform::identity())
                    .is_ok()
            )
        }),
    ];
    for (name, call) in calls {
        let count = allocations(|| {
            for _ in 0..10 {
                call(&mut ws);
            }
        });
        assert_eq!(count, 0, "{name} allocated {count} times in 10 calls");
    }
    // The counter works.
    assert!(allocations(|| drop(std::hint::black_box(vec![1.0; 8]))) > 0);
}
