//! The TOML scene reader, and the round trip of what it reads.
#![no_main]

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    marcher_fuzz::toml(data);
});
