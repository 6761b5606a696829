//! The unit tests' fixed-seed random numbers: a 64-bit linear congruential generator (Knuth's
//! MMIX constants), enough for scattering test points and no dependency.

/// The generator's next state.
fn step(state: &mut u64) -> u64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    *state
}

/// Draws uniform in `[lo, hi)` from the generator seeded with `seed` (53 bits of each state).
pub(crate) fn uniform(seed: u64) -> impl FnMut(f64, f64) -> f64 {
    let mut state = seed;
    move |lo, hi| lo + (hi - lo) * ((step(&mut state) >> 11) as f64 / (1u64 << 53) as f64)
}

/// Draws below `n` (`n > 0`) from the generator seeded with `seed` (the state's top 31 bits,
/// modulo `n`).
pub(crate) fn below(seed: u64) -> impl FnMut(u64) -> u64 {
    let mut state = seed;
    move |n| (step(&mut state) >> 33) % n
}
