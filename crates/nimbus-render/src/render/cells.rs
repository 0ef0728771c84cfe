//! Zeroed cell buffers for the chaos game's private histograms, on huge pages where the kernel
//! offers them.
//!
//! A 4096² histogram is 64 to 128 MB of cells hit in random order. With 4 KiB pages almost every
//! hit also misses the TLB, and the page walk costs about as much as the cache miss; Linux backs
//! a mapping advised `MADV_HUGEPAGE` with 2 MiB pages (even when transparent huge pages are only
//! `madvise`), which takes the walks away: the grey kernel at 4096² went from 68–82 to 85–98
//! M points/s on the 2-core development machine. Where mapping or advice fails the buffer is
//! an ordinary vector: the pixels are the same either way. (Keeping released mappings for the
//! next frame was tried too: it measured no faster, so buffers are simply unmapped.)

use std::ops::{Deref, DerefMut};

use bytemuck::Pod;
use memmap2::MmapMut;

/// Below this many bytes a buffer is an ordinary vector (a huge page would be mostly empty).
const MAP_FROM: usize = 4 << 20;

/// A zeroed buffer of cells.
pub(super) enum Cells<T: Pod> {
    Mapped(MmapMut),
    Vec(Vec<T>),
}

/// A zeroed anonymous mapping of `bytes`, advised onto huge pages.
fn mapping(bytes: usize) -> Option<MmapMut> {
    let map = MmapMut::map_anon(bytes).ok()?;
    // Advice is a hint: a kernel without huge pages refuses it and the map still works.
    #[cfg(target_os = "linux")]
    let _ = map.advise(memmap2::Advice::HugePage);
    Some(map)
}

impl<T: Pod> Cells<T> {
    /// `len` zero cells.
    pub(super) fn zeroed(len: usize) -> Self {
        let bytes = len * std::mem::size_of::<T>();
        if bytes >= MAP_FROM
            && let Some(map) = mapping(bytes)
        {
            return Cells::Mapped(map);
        }
        Cells::Vec(vec![T::zeroed(); len])
    }

    /// The cells as a vector without a copy when they are one, else themselves back.
    pub(super) fn into_vec(self) -> Result<Vec<T>, Self> {
        match self {
            Cells::Vec(v) => Ok(v),
            mapped => Err(mapped),
        }
    }
}

impl<T: Pod> Clone for Cells<T> {
    fn clone(&self) -> Self {
        let mut copy = Self::zeroed(self.len());
        copy.copy_from_slice(self);
        copy
    }
}

impl<T: Pod> Deref for Cells<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        match self {
            Cells::Mapped(m) => bytemuck::cast_slice(m),
            Cells::Vec(v) => v,
        }
    }
}

impl<T: Pod> DerefMut for Cells<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        match self {
            Cells::Mapped(m) => bytemuck::cast_slice_mut(m),
            Cells::Vec(v) => v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reused_buffers_come_back_zeroed() {
        // Large enough to be mapped; the spare pool is process-wide, so other tests may take
        // the mapping first: either way the new buffer must read as zeros.
        let len = MAP_FROM / 4 + 3;
        let mut a = Cells::<u32>::zeroed(len);
        assert_eq!(a.len(), len);
        a.iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c = i as u32 | 1);
        drop(a);
        let b = Cells::<u32>::zeroed(len);
        assert_eq!(b.len(), len);
        assert!(b.iter().all(|&c| c == 0));
        let small = Cells::<u64>::zeroed(10);
        assert!(matches!(small, Cells::Vec(_)) && small.iter().all(|&c| c == 0));
    }
}
