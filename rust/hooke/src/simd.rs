//! Run-time choice of the instruction set the hot kernels are compiled for.
//!
//! Each kernel body is written once as generic Rust and compiled several times
//! under `#[target_feature]`; the fastest variant the CPU supports runs. No
//! variant may contract `a*b+c` into an FMA (Rust never does unasked), so all
//! variants give identical bits.
//!
//! The cloth stencil also has hand-written passes chosen by level: on x86-64
//! with AVX-512 (FMA, equal to round-off), and on aarch64 with NEON (the
//! portable operations in their order, equal bit for bit), which runs only when
//! forced: the compiled baseline is already vectorised with NEON and the pass
//! has not been shown faster on a phone.

use std::sync::atomic::{AtomicU8, Ordering};

/// An instruction-set level a kernel variant is compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum SimdLevel {
    /// The target's baseline (SSE2 on x86-64, NEON on aarch64).
    Baseline = 1,
    /// AVX2 + FMA (x86-64).
    Avx2 = 2,
    /// AVX-512 F/VL/DQ/BW (x86-64).
    Avx512 = 3,
    /// NEON (aarch64): the baseline's compiled kernels plus the hand-written NEON stencil.
    /// Never detected, only forced (see the module note). Ranked above the x86-64 levels
    /// only to keep one order; a CPU runs its own architecture's.
    Neon = 4,
}

static FORCED: AtomicU8 = AtomicU8::new(0);

fn has_neon() -> bool {
    #[cfg(target_arch = "aarch64")]
    {
        std::arch::is_aarch64_feature_detected!("neon")
    }
    #[cfg(not(target_arch = "aarch64"))]
    {
        false
    }
}

impl SimdLevel {
    /// The best level this CPU runs.
    pub fn detected() -> SimdLevel {
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx512f")
                && is_x86_feature_detected!("avx512vl")
                && is_x86_feature_detected!("avx512dq")
                && is_x86_feature_detected!("avx512bw")
            {
                return SimdLevel::Avx512;
            }
            if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
                return SimdLevel::Avx2;
            }
        }
        SimdLevel::Baseline
    }

    /// Whether this CPU runs kernels of this level.
    fn runs(self, detected: SimdLevel) -> bool {
        match self {
            SimdLevel::Baseline => true,
            // The x86-64 levels include the ones below them.
            SimdLevel::Avx2 | SimdLevel::Avx512 => self <= detected,
            SimdLevel::Neon => has_neon(),
        }
    }

    /// The level kernels use now: the detected one, or with [`SimdLevel::force`] the best
    /// this CPU runs that is not above the forced one (on aarch64, forcing `Neon` selects it).
    pub fn current() -> SimdLevel {
        let detected = Self::detected();
        let cap = match FORCED.load(Ordering::Relaxed) {
            1 => SimdLevel::Baseline,
            2 => SimdLevel::Avx2,
            3 => SimdLevel::Avx512,
            4 => SimdLevel::Neon,
            _ => return detected,
        };
        [SimdLevel::Neon, SimdLevel::Avx512, SimdLevel::Avx2]
            .into_iter()
            .find(|l| *l <= cap && l.runs(detected))
            .unwrap_or(SimdLevel::Baseline)
    }

    /// Caps the level (for benchmarks and tests comparing variants); `None` restores detection.
    pub fn force(level: Option<SimdLevel>) {
        FORCED.store(level.map_or(0, |l| l as u8), Ordering::Relaxed);
    }

    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Baseline => "baseline",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
            SimdLevel::Neon => "neon",
        }
    }
}

/// Defines `$name` dispatching to variants of the `#[inline(always)]` function `$body`.
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident<$T:ident: Real $(, const $C:ident: bool)*>($($arg:ident: $ty:ty),* $(,)?) => $body:ident) => {
        $crate::simd::multiversion! {
            $(#[$m])* $vis fn $name<$T: Real $(, const $C: bool)*>($($arg: $ty),*) -> () => $body
        }
    };
    ($(#[$m:meta])* $vis:vis fn $name:ident<$T:ident: Real $(, const $C:ident: bool)*>($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty => $body:ident) => {
        $(#[$m])*
        #[allow(clippy::too_many_arguments, clippy::unused_unit)]
        $vis fn $name<$T: Real $(, const $C: bool)*>($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma")]
                #[allow(clippy::too_many_arguments, clippy::unused_unit)]
                unsafe fn avx512<$T: Real $(, const $C: bool)*>($($arg: $ty),*) -> $ret { $body::<$T $(, $C)*>($($arg),*) }
                #[target_feature(enable = "avx2,fma")]
                #[allow(clippy::too_many_arguments, clippy::unused_unit)]
                unsafe fn avx2<$T: Real $(, const $C: bool)*>($($arg: $ty),*) -> $ret { $body::<$T $(, $C)*>($($arg),*) }
                match $crate::simd::SimdLevel::current() {
                    // SAFETY: the level is only reported when the CPU has these features.
                    $crate::simd::SimdLevel::Avx512 => return unsafe { avx512::<$T $(, $C)*>($($arg),*) },
                    $crate::simd::SimdLevel::Avx2 => return unsafe { avx2::<$T $(, $C)*>($($arg),*) },
                    $crate::simd::SimdLevel::Baseline | $crate::simd::SimdLevel::Neon => {}
                }
            }
            $body::<$T $(, $C)*>($($arg),*)
        }
    };
}
pub(crate) use multiversion;
