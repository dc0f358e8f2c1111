//! A script of SBS-1 traffic (dense addresses, bursts, clock jumps, garbage) through the whole
//! update loop of `watch`, replayed and live (fuzz/src/checks.rs, `feed`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = ascent_fuzz::checks::feed(data);
});
