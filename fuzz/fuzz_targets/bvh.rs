//! Fuzzes the bvh reader (see reader_target.rs).
#![no_main]

#[path = "reader_target.rs"]
mod reader_target;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    reader_target::check(data, "bvh", furi::readers::bvh::read)
});
