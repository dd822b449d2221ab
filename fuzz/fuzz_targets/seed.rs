//! The reader of the seed's configuration and scene files (split at the first 0xFF byte).
#![no_main]

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    marcher_fuzz::seed(data);
});
