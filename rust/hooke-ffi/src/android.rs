//! Two JNI entry points beside UniFFI, for the Android app's SurfaceView:
//! a Java `android.view.Surface` cannot cross UniFFI, so the app turns it
//! into an `ANativeWindow*` here and hands that (as a `Long`) to
//! `Renderer.attachAndroidWindow`.
//!
//! Kotlin side (`package dev.hooke`):
//!
//! ```kotlin
//! object HookeSurface {
//!     @JvmStatic external fun windowFromSurface(surface: android.view.Surface): Long
//!     @JvmStatic external fun releaseWindow(window: Long)
//! }
//! ```
//!
//! `windowFromSurface` acquires a reference to the window (0 when the surface
//! is null or invalid); the app keeps it until after `Renderer.detach()` and
//! then calls `releaseWindow` once. Neither can unwind into the JVM.

use std::panic::catch_unwind;

use jni_sys::{JNIEnv, jclass, jlong, jobject};

/// `ANativeWindow_fromSurface` (acquires a reference); 0 for a null surface or env.
///
/// # Safety
/// Called by the JVM with a valid `env` and a `Surface` or null.
#[unsafe(no_mangle)]
pub unsafe extern "system" fn Java_dev_hooke_HookeSurface_windowFromSurface(
    env: *mut JNIEnv,
    _class: jclass,
    surface: jobject,
) -> jlong {
    if env.is_null() || surface.is_null() {
        return 0;
    }
    // SAFETY: the JVM passes a live env and surface for the duration of the call.
    catch_unwind(|| unsafe { ndk_sys::ANativeWindow_fromSurface(env, surface) } as usize as jlong).unwrap_or(0)
}

/// `ANativeWindow_release` of a window from `windowFromSurface` (0 is ignored).
///
/// # Safety
/// `window` must come from `windowFromSurface` and be released once.
#[unsafe(no_mangle)]
pub unsafe extern "system" fn Java_dev_hooke_HookeSurface_releaseWindow(
    _env: *mut JNIEnv,
    _class: jclass,
    window: jlong,
) {
    if window == 0 {
        return;
    }
    let window = window as usize as *mut ndk_sys::ANativeWindow;
    // SAFETY: the app passes a window it acquired with windowFromSurface, once.
    let _ = catch_unwind(|| unsafe { ndk_sys::ANativeWindow_release(window) });
}
