//! A header's count does not size an allocation: a file that announces 10⁹ entries and
//! holds one is refused without allocating for the rest. Alone in this binary: the
//! allocator below counts every allocation of the process.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use hooke_mesh::parse_tetgen;

/// The system allocator, recording the largest single request.
struct Largest;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to `System` unchanged.
unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Largest = Largest;

const NODE: &str = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";

#[test]
fn announced_counts_do_not_size_allocations() {
    let cases = [
        ("1000000000 3 0 0\n1 0 0 0\n", "1 4 0\n1 1 2 3 4\n", "x.node:3: file ends after 1 of 1000000000 points"),
        (NODE, "1000000000 4 0\n1 1 2 3 4\n", "x.ele:3: file ends after 1 of 1000000000 tets"),
        ("4294967295 3 0 0\n1 0 0 0\n", "1 4 0\n1 1 2 3 4\n", "x.node:3: file ends after 1 of 4294967295 points"),
    ];
    for (node, ele, want) in cases {
        LARGEST.store(0, Ordering::Relaxed);
        let err = parse_tetgen("x.node", node, "x.ele", ele).unwrap_err().to_string();
        let largest = LARGEST.load(Ordering::Relaxed);
        assert_eq!(err, want);
        assert!(largest < 4096, "{want}: an allocation of {largest} bytes");
    }
}
