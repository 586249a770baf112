//! The program's allocator: the system's, asking Linux for transparent huge
//! pages (2 MiB) inside every block of [`MIN_BLOCK`] or more.
//!
//! Most Linux kernels give huge pages only to memory that asks for them
//! (`/sys/kernel/mm/transparent_hugepage/enabled` is `madvise`), and a
//! fresh buffer costs one page fault per 4 KiB page it touches: the BVH
//! build of the 871k dragon writes about 200 MB of new buffers, and its
//! page faults took about 45 % of the build. Embree's allocator asks for
//! huge pages for its large blocks in the same way (`os_malloc` in its
//! `common/sys/alloc.cpp`).
//!
//! Only the whole huge pages inside a block are marked, so no memory
//! outside the block becomes resident; a block filled from its start (a
//! `Vec`) costs at most one partly used huge page more than in 4 KiB pages.
//! Where the kernel has no transparent huge pages the request fails and
//! nothing changes.

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, with huge pages for large blocks.
pub struct HugePages;

/// The size of a transparent huge page on x86-64 and most aarch64 kernels.
const HUGE_PAGE: usize = 2 << 20;

/// Blocks from this size up are marked: a smaller one holds at most one
/// whole huge page, which saves fewer faults than the system call costs.
const MIN_BLOCK: usize = 4 << 20;

// SAFETY: every block comes from and goes back to `System` with the layout
// the caller gave; `advise` only sets a paging hint on memory inside a block
// just returned, and never reads or writes it.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        let block = unsafe { System.alloc(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let block = unsafe { System.alloc_zeroed(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn dealloc(&self, block: *mut u8, layout: Layout) {
        // SAFETY: as for `alloc`.
        unsafe { System.dealloc(block, layout) }
    }

    unsafe fn realloc(&self, block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let block = unsafe { System.realloc(block, layout, new_size) };
        advise(block, new_size);
        block
    }
}

/// Ask for huge pages on the whole 2 MiB pages of `[block, block + size)`.
fn advise(block: *mut u8, size: usize) {
    if block.is_null() || size < MIN_BLOCK {
        return;
    }
    let start = (block as usize).next_multiple_of(HUGE_PAGE);
    let end = (block as usize + size) / HUGE_PAGE * HUGE_PAGE;
    if end > start {
        #[cfg(target_os = "linux")]
        // SAFETY: the range lies inside a live block of this process; the
        // hint changes how it is paged, never its contents. A failure (no
        // transparent huge pages) leaves the block as it was.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    /// The `VmFlags` line of the mapping in `/proc/self/smaps` that holds `addr`.
    fn vm_flags(addr: usize) -> String {
        let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
        let mut inside = false;
        for line in smaps.lines() {
            let range = line.split_whitespace().next().and_then(|r| r.split_once('-'));
            if let Some((lo, hi)) = range
                && let (Ok(lo), Ok(hi)) = (usize::from_str_radix(lo, 16), usize::from_str_radix(hi, 16))
            {
                inside = (lo..hi).contains(&addr);
            } else if inside && let Some(flags) = line.strip_prefix("VmFlags:") {
                return flags.to_string();
            }
        }
        panic!("no mapping holds {addr:#x}");
    }

    #[test]
    fn large_blocks_ask_for_huge_pages_and_keep_their_contents() {
        if !std::path::Path::new("/sys/kernel/mm/transparent_hugepage").exists() {
            eprintln!("skipped: this kernel has no transparent huge pages");
            return;
        }
        let layout = Layout::from_size_align(3 * HUGE_PAGE + 12345, 64).unwrap();
        // SAFETY: a non-zero layout; the block is written within its size,
        // grown with `realloc` and freed with the layout it then has.
        unsafe {
            let block = HugePages.alloc(layout);
            assert!(!block.is_null());
            let inner = (block as usize).next_multiple_of(HUGE_PAGE);
            assert!(
                vm_flags(inner).split_whitespace().any(|f| f == "hg"),
                "no MADV_HUGEPAGE on {inner:#x}: {}",
                vm_flags(inner)
            );
            for i in (0..layout.size()).step_by(4096) {
                *block.add(i) = (i / 4096) as u8;
            }
            let grown = HugePages.realloc(block, layout, 2 * layout.size());
            assert!(!grown.is_null());
            for i in (0..layout.size()).step_by(4096) {
                assert_eq!(*grown.add(i), (i / 4096) as u8);
            }
            let inner = (grown as usize).next_multiple_of(HUGE_PAGE);
            assert!(vm_flags(inner).split_whitespace().any(|f| f == "hg"));
            HugePages.dealloc(grown, Layout::from_size_align(2 * layout.size(), 64).unwrap());
        }
    }
}
