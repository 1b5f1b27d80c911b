//! The one dispatch of the vector kernels: the instruction set is read once from the CPU
//! ([`detected`]) and every kernel, written out with intrinsics ([`super::kernels`],
//! [`super::screen`]) or compiled three times from one body ([`super::kernels::multiversion`]),
//! takes its variant by [`level`]. Every variant does the same IEEE operations in the same order,
//! so the choice changes the speed, never a bit; [`capped`] runs code with the narrower variants
//! so that the tests check each against the others on any host (the AVX2 kernels on an AVX-512
//! CPU too).
use std::cell::Cell;
use std::sync::OnceLock;

/// An instruction-set level of the kernels, narrowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// Any CPU: the portable loops.
    Portable,
    /// AVX2 with FMA and F16C (every x86-64 CPU with AVX2 has the other two).
    Avx2,
    /// AVX-512F (with the AVX2 level's features).
    Avx512,
}

impl Level {
    pub const ALL: [Level; 3] = [Level::Portable, Level::Avx2, Level::Avx512];
}

/// The widest level this CPU runs, read once.
pub fn detected() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 = std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("f16c");
            if avx2 && std::arch::is_x86_feature_detected!("avx512f") {
                return Level::Avx512;
            }
            if avx2 {
                return Level::Avx2;
            }
        }
        Level::Portable
    })
}

thread_local! {
    static CAP: Cell<Level> = const { Cell::new(Level::Avx512) };
}

/// The level the kernels take on this thread: [`detected`], or narrower inside [`capped`].
#[inline]
pub fn level() -> Level {
    detected().min(CAP.with(Cell::get))
}

/// Run `f` with the kernels of this thread at most at level `cap` (the tests' way to run each
/// variant on one CPU). The results are the same bits at every level.
pub fn capped<R>(cap: Level, f: impl FnOnce() -> R) -> R {
    let before = CAP.with(|c| c.replace(cap));
    struct Restore(Level);
    impl Drop for Restore {
        fn drop(&mut self) {
            CAP.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(before);
    f()
}
