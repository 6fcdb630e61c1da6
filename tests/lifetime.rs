//! What an instance owns is freed with it, and a freed handle is dead for good:
//! fmi2FreeInstance frees the FMU states the host left open (FMI 2.0: it frees all that
//! the FMU allocated for the instance), and a second fmi2FreeInstance, or any call, with
//! a freed handle touches no other instance, even one the allocator put at the old
//! address. A byte-counting global allocator watches this test's thread.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

use common::*;
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::models::{double_track, single_track};

struct Counting;
static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);

thread_local! {
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn counted() -> bool {
    COUNTED.try_with(|c| c.get()).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if counted() {
            LIVE_BYTES.fetch_add(l.size() as isize, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        if counted() {
            LIVE_BYTES.fetch_sub(l.size() as isize, Ordering::SeqCst);
        }
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Instantiates, initializes and steps once, opens `open` FMU states (one of them
/// deserialized), and frees the instance without freeing the states.
fn cycle(host: &Host, guid: &str, open: usize) {
    let c = host.ready_model(CS, guid, &[], None);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.01, 1) }, 0);
    let mut states = vec![std::ptr::null_mut(); open];
    for s in states.iter_mut() {
        assert_eq!(unsafe { fmi2GetFMUstate(c, s) }, 0);
    }
    if let Some(&first) = states.first() {
        let mut n = 0;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(c, first, &mut n) }, 0);
        let mut bytes = vec![0u8; n];
        assert_eq!(unsafe { fmi2SerializeFMUstate(c, first, bytes.as_mut_ptr() as *mut Fmi2Byte, n) }, 0);
        let mut back = std::ptr::null_mut();
        assert_eq!(unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const Fmi2Byte, n, &mut back) }, 0);
    }
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn free_instance_frees_the_open_states_and_a_freed_handle_stays_dead() {
    let host = Host::new();
    COUNTED.with(|c| c.set(true));
    for guid in [single_track::md::GUID, double_track::md::GUID] {
        // Warm-up: the handle table's first node and the logger's buffers stay.
        cycle(&host, guid, 10);
        let before = LIVE_BYTES.load(Ordering::SeqCst);
        for _ in 0..5 {
            cycle(&host, guid, 10);
        }
        let lost = LIVE_BYTES.load(Ordering::SeqCst) - before;
        assert_eq!(lost, 0, "{guid}: 5 instances freed with 11 open FMU states each left {lost} bytes");
    }
    COUNTED.with(|c| c.set(false));

    // A stale handle: freed, then the allocator may well give the next instance the same
    // address (the same size was freed just before). Calls with the stale handle are
    // refused, a second free is a no-op, and the new instance lives on.
    let a = host.instantiate(CS);
    unsafe { fmi2FreeInstance(a) };
    let b = host.ready(CS, &[], None);
    assert_ne!(a, b, "a handle was handed out twice");
    assert_eq!(unsafe { fmi2DoStep(a, 0.0, 0.01, 1) }, 3);
    unsafe { fmi2FreeInstance(a) };
    assert_eq!(unsafe { fmi2DoStep(b, 0.0, 0.01, 1) }, 0, "{}", host.last());
    // A freed FMU state handle is refused the same way.
    let mut s = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(b, &mut s) }, 0);
    let stale = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(b, &mut s) }, 0);
    assert!(s.is_null());
    assert_eq!(unsafe { fmi2SetFMUstate(b, stale) }, 3);
    let mut again = stale;
    assert_eq!(unsafe { fmi2FreeFMUstate(b, &mut again) }, 3);
    assert_eq!(unsafe { fmi2DoStep(b, 0.01, 0.01, 1) }, 0, "{}", host.last());
    unsafe { fmi2FreeInstance(b) };
}
