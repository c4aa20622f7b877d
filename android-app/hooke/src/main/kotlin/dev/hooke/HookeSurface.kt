package dev.hooke

/**
 * The JNI entry point for the renderer's surface: an `ANativeWindow` from an Android
 * `Surface` (`ANativeWindow_fromSurface`, which takes a reference), and its release
 * (`ANativeWindow_release`). The window is passed to `Renderer.attachAndroidWindow` as a
 * `ULong`; release it after `Renderer.detach()`. Implemented in rust/hooke-ffi/src/android.rs
 * (`Java_dev_hooke_HookeSurface_windowFromSurface`, `Java_dev_hooke_HookeSurface_releaseWindow`).
 */
object HookeSurface {
    init {
        System.loadLibrary("hooke_ffi")
    }

    /** The surface's `ANativeWindow*` (0 if it has none). */
    @JvmStatic external fun windowFromSurface(surface: android.view.Surface): Long

    @JvmStatic external fun releaseWindow(window: Long)
}
