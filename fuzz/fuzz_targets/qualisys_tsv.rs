//! Fuzzes the qualisys_tsv reader (see reader_target.rs).
#![no_main]

#[path = "reader_target.rs"]
mod reader_target;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    reader_target::check(data, "tsv", furi::readers::qualisys_tsv::read)
});
