//! The lane code compiled a second time at eight lanes, two AVX2 registers a value: a
//! fleet steps eight ships at a time where the CPU has AVX2 but not AVX-512
//! ([`crate::lanes::cpu`]; with AVX-512 it is [`crate::lanes::wide16`]).
//!
//! These are the same source files as the four-lane code, included again by path with
//! `width8.rs` for `width4.rs`: the width is the only difference, so the operations of a
//! lane, and therefore its bits, are the same in any copy (lanes never mix, see
//! [`crate::lanes::simd`]). The constant records are shared; their lane forms are the
//! same generic types at the other width ([`consts`]). What the fleet does not call at
//! this width (the single-ship step's helpers) is compiled but unused here.
#![allow(dead_code)]
// Each file `wider_copy!` names is also a module of `crate::lanes`: loading it again is
// the point.
#![allow(clippy::duplicate_mod)]

wider_copy!("width8.rs");
