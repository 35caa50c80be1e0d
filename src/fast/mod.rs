//! Performance code, apart from the model's equations: each piece gives the same bits as the
//! plain computation it replaces (tested against it), and is kept because a benchmark showed it
//! earns its place (docs/PERFORMANCE.md, "What each piece of `fast` earns").
//!
//! - [`exp`], [`ln`]: libm's exp and log, branch-free so their loops vectorise (the initial
//!   maps of eqs. 3-7 and the sums behind r_TPM).
//! - [`lanes`]: the hot loops run in the widest vector lanes the CPU has (AVX-512, AVX2).
//! - [`pages`]: per-cell arrays on transparent huge pages (fewer TLB misses on wide maps).
//! - [`prefetch`]: disc rows and crop cells asked for ahead, for the Python package's
//!   vectorised env (many missions stepped in turn on one core).

pub mod exp;
pub mod lanes;
pub mod ln;
pub mod pages;
pub mod prefetch;
