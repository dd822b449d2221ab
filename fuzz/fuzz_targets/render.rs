//! Scene → validate → a one-pixel render with a finite colour.
#![no_main]

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    marcher_fuzz::render(data);
});
