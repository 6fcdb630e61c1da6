//! The handles the host holds: numbers never reused in the process, not addresses.
//!
//! An `fmi2Component` or `fmi2FMUstate` the FMU hands out is a fresh value of a counter,
//! looked up in a table before anything is dereferenced. A host that calls with a freed
//! handle (a second fmi2FreeInstance, a state freed twice) gets fmi2Error or nothing at
//! all, never another instance: the allocator may give a new instance the old one's
//! address, but never its handle. The cost is one uncontended lock and one map look-up per
//! call, no allocation.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use super::instance::Instance;

/// Spaced like aligned pointers, so that hosts which print or hash them see nothing odd.
const SPACING: usize = 16;

static NEXT: AtomicUsize = AtomicUsize::new(SPACING);

/// A handle this process has never handed out before (2^60 of them, enough forever).
pub fn fresh() -> usize {
    NEXT.fetch_add(SPACING, Ordering::Relaxed)
}

/// Live instances by handle. The address is kept as a number: the table only finds an
/// instance, each call's exclusive use of it is the host's part of the contract (FMI 2.0
/// allows no concurrent calls on one instance).
static INSTANCES: Mutex<BTreeMap<usize, usize>> = Mutex::new(BTreeMap::new());

fn instances() -> MutexGuard<'static, BTreeMap<usize, usize>> {
    // A panic never happens while the table is locked; if one did, the map is still whole.
    INSTANCES.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Takes ownership of `inst` and returns its new handle.
pub fn register(inst: Box<Instance>) -> usize {
    let handle = fresh();
    instances().insert(handle, Box::into_raw(inst) as usize);
    handle
}

/// The live instance behind `handle`, if any.
pub fn lookup(handle: usize) -> Option<*mut Instance> {
    instances().get(&handle).map(|&p| p as *mut Instance)
}

/// Removes `handle` and gives the instance back to be dropped; `None` if it is not live.
pub fn unregister(handle: usize) -> Option<Box<Instance>> {
    let mut table = instances();
    let p = table.remove(&handle)?;
    if table.is_empty() {
        // An empty BTreeMap keeps its root node; a host that unloads the library after
        // freeing every instance (fmpy does, after each simulation) would lose it.
        *table = BTreeMap::new();
    }
    drop(table);
    // SAFETY: `p` came from Box::into_raw in `register` and left the table just now, so
    // this is its only owner.
    Some(unsafe { Box::from_raw(p as *mut Instance) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_never_reused() {
        let a = fresh();
        let b = fresh();
        assert!(b > a && a.is_multiple_of(SPACING) && b.is_multiple_of(SPACING));
        assert!(lookup(a).is_none() && unregister(b).is_none());
    }
}
