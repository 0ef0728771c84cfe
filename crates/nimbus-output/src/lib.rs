//! nimbus's encoders (L3): [`output`] (PNG, GIF, video, PLY and OpenVDB encoding, frame naming,
//! the resume manifest). They encode images, points and grids, whoever drew them: this crate
//! depends only on `nimbus-base`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod output;
