//! Segmentation jobs: the outputs of `nimbus segment` and the `jobs` of scene files.
