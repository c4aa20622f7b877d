# JNA finds classes, fields and the native library by name; the bindings' structures and
# callbacks are reached by reflection.
-keep class com.sun.jna.** { *; }
-keep class * implements com.sun.jna.** { *; }
-keep class dev.hooke.** { *; }
-dontwarn java.awt.**
