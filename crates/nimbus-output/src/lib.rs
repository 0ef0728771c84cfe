//! nimbus's encoders (L3): [`output`] (PNG, GIF, video and PLY encoding, frame naming, the
//! resume manifest). They encode images and points, whoever drew them: this crate depends only
//! on `nimbus-base`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod output;
