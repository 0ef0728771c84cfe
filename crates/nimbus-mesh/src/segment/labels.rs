//! Canonical labels: segments numbered 0..k-1 in order of their first face, so that two runs
//! producing the same partition write byte-identical files.

/// Renumbers `labels` in place so that the first face is in segment 0, the next face with a
/// new label in segment 1, and so on; returns the number of segments.
pub fn canonicalize(labels: &mut [u32]) -> usize {
    let max = labels.iter().copied().max().map_or(0, |m| m as usize + 1);
    // Dense table when labels are small (the usual case), a map otherwise.
    if max <= labels.len().saturating_mul(4).max(1024) {
        let mut map = vec![u32::MAX; max];
        let mut next = 0u32;
        for l in labels.iter_mut() {
            let slot = &mut map[*l as usize];
            if *slot == u32::MAX {
                *slot = next;
                next += 1;
            }
            *l = *slot;
        }
        next as usize
    } else {
        let mut map = std::collections::HashMap::new();
        for l in labels.iter_mut() {
            let n = map.len() as u32;
            *l = *map.entry(*l).or_insert(n);
        }
        map.len()
    }
}

/// Whether `labels` are already canonical.
pub fn is_canonical(labels: &[u32]) -> bool {
    let mut next = 0u32;
    for &l in labels {
        if l > next {
            return false;
        }
        if l == next {
            next += 1;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_appearance_order() {
        let mut l = vec![7, 7, 3, 9, 3, 0];
        assert_eq!(canonicalize(&mut l), 4);
        assert_eq!(l, vec![0, 0, 1, 2, 1, 3]);
        assert!(is_canonical(&l));
        assert!(!is_canonical(&[1, 0]));
        let mut big = vec![u32::MAX - 1, 5, u32::MAX - 1];
        assert_eq!(canonicalize(&mut big), 2);
        assert_eq!(big, vec![0, 1, 0]);
    }
}
