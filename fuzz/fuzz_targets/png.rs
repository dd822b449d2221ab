//! The reader of scenes embedded in PNGs.
#![no_main]

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    marcher_fuzz::png(data);
});
