//! No heap allocation inside a plant step or the core algorithms: a counting global allocator
//! (this test binary only) sees none during the hot calls. It counts the calling thread's
//! allocations only: the test harness's own thread allocates now and then on a loaded machine.

mod common;

use mobman::model::{bias, crba, frame_jacobian, gravity, rnea, Data};
use mobman::nonholonomic::{reduced_dynamics, ReducedData};
use mobman::plant::Analytic;
use nalgebra::DVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: a thread being torn down has no counter left, and is not measured.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn hot_paths_do_not_allocate() {
    let model = common::model("report_ch4.urdf", 9.81);
    let mut data = Data::new(&model);
    let mut reduced = ReducedData::new(&model);
    let q = DVector::from_element(model.nv(), 0.3);
    let v = DVector::from_element(model.nv(), 0.2);
    let nu = DVector::from_element(model.nu(), 0.2);
    let frame = model.end_effector.expect("arm");
    let count = allocations_during(|| {
        for _ in 0..100 {
            crba(&model, &mut data, &q);
            rnea(&model, &mut data, &q, &v, &v);
            bias(&model, &mut data, &q, &v);
            gravity(&model, &mut data, &q);
            frame_jacobian(&model, &mut data, &q, frame);
            reduced_dynamics(&model, &mut data, &mut reduced, &q, &nu);
        }
    });
    assert_eq!(count, 0, "the algorithms allocated {count} times");

    let mut plant = Analytic::new(model.clone(), model.neutral(), nu, 1e-3).expect("valid");
    let torques = vec![0.5; model.nu()];
    let count = allocations_during(|| {
        for _ in 0..1000 {
            plant.set_torques(&torques).expect("torques");
            plant.step().expect("step");
        }
    });
    assert_eq!(count, 0, "1000 plant steps allocated {count} times");
}
