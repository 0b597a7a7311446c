//! Random words fetched from the caller's generator a batch at a time.
//!
//! The resamplers receive a `&mut dyn Rng`, so every `next_u64` is a dynamic call into the
//! generator, several times the cost of the word itself for `StdRng`. [`Words`] fetches a batch
//! with one `fill_bytes` call instead. For `rand`'s block generators (ChaCha, hence `StdRng`)
//! `fill_bytes` yields the bytes of the words that successive `next_u64` calls would return, so
//! a scheme that fetches exactly as many words as it uses draws the same numbers as one that
//! calls `next_u64` per draw (checked against point-by-point reference implementations in
//! `tests/it/resampling_reference.rs`). Any generator gives the same output for the same seed.

use std::convert::Infallible;

use rand::{Rng, TryRng};

/// Words per batch.
pub(crate) const WORDS: usize = 32;

/// A batch of random words from a generator.
pub(crate) struct Words<'a> {
    rng: &'a mut dyn Rng,
    words: [u64; WORDS],
    pos: usize,
    len: usize,
}

impl<'a> Words<'a> {
    /// An empty batch over `rng`.
    pub(crate) fn new(rng: &'a mut dyn Rng) -> Self {
        Words {
            rng,
            words: [0; WORDS],
            pos: 0,
            len: 0,
        }
    }

    /// Replaces the batch by exactly `count` (at most [`WORDS`]) new words.
    #[inline]
    pub(crate) fn fetch(&mut self, count: usize) {
        let mut bytes = [0u8; 8 * WORDS];
        let bytes = &mut bytes[..8 * count];
        self.rng.fill_bytes(bytes);
        for (w, b) in self.words.iter_mut().zip(bytes.chunks_exact(8)) {
            *w = u64::from_le_bytes(b.try_into().expect("8 bytes"));
        }
        self.pos = 0;
        self.len = count;
    }

    /// The next fetched word; the caller has fetched enough.
    #[inline(always)]
    pub(crate) fn word(&mut self) -> u64 {
        let w = self.words[self.pos];
        self.pos += 1;
        w
    }

    /// The next fetched word as a uniform in `[0, 1)`, exactly as `rand`'s `random::<f64>()`
    /// turns a `next_u64` into one (its 53 high bits times 2⁻⁵³).
    #[inline(always)]
    pub(crate) fn uniform(&mut self) -> f64 {
        unit(self.word())
    }
}

/// `rand`'s conversion of a word to a uniform `f64` in `[0, 1)`.
#[inline(always)]
pub(crate) fn unit(word: u64) -> f64 {
    // The shifted value is below 2⁵³: the signed conversion is exact and one instruction.
    ((word >> 11) as i64) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// As a generator (for `rand_distr`'s samplers), a [`Words`] refills a whole batch whenever it
/// runs out, so it may fetch words it never uses.
impl TryRng for Words<'_> {
    type Error = Infallible;

    #[inline(always)]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        if self.pos == self.len {
            self.fetch(WORDS);
        }
        Ok(self.word())
    }

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        self.try_next_u64().map(|w| w as u32)
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(8) {
            let w = self.try_next_u64()?.to_le_bytes();
            chunk.copy_from_slice(&w[..chunk.len()]);
        }
        Ok(())
    }
}
