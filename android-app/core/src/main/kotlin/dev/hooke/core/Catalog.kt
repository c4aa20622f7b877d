package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.Integrator
import dev.hooke.ModelKind
import dev.hooke.SceneConfig
import dev.hooke.Simulation
import dev.hooke.availableBackends

/** What the pickers offer, named as the `hooke` command spells them. */
object Catalog {
    val models: List<ModelKind> = ModelKind.entries
    val integrators: List<Integrator> = Integrator.entries
    val backends: List<Backend> = Backend.entries

    /** The resolutions offered for [model]: the paper's sizes, and a small cloth for slow phones. */
    fun resolutions(model: ModelKind): List<String> = when (model) {
        ModelKind.CLOTH -> listOf("20x20", "50x50", "70x70", "100x100", "200x200", "500x400", "700x500")
        ModelKind.BOX, ModelKind.SPHERE, ModelKind.TORUS -> listOf("small", "medium", "large")
        ModelKind.DROP -> listOf("3858", "4737", "7282", "10223", "20587", "38233")
    }

    fun defaultResolution(model: ModelKind): String = when (model) {
        ModelKind.CLOTH -> "50x50"
        ModelKind.DROP -> "3858"
        else -> "small"
    }

    fun name(model: ModelKind): String = model.name.lowercase()

    fun name(integrator: Integrator): String = integrator.name.lowercase()

    fun name(backend: Backend): String = backend.name.lowercase().replace('_', '-')
}

/** The user's choice of scene: what the pickers show. [dt] null is the automatic time step. */
data class Selection(
    val model: ModelKind = ModelKind.CLOTH,
    val resolution: String = Catalog.defaultResolution(model),
    val integrator: Integrator = Integrator.EULER,
    val backend: Backend = Backend.SERIAL,
    /** Fixed time step, s; null picks it from the scene's stiffness. */
    val dt: Double? = null,
    /** Worker threads of the threaded backends; null = every core. */
    val threads: UInt? = null,
) {
    fun toSceneConfig(): SceneConfig = SceneConfig(
        model = model,
        resolution = resolution,
        integrator = integrator,
        backend = backend,
        threads = threads,
        dt = dt,
    )

    /** The same scene on a new model, at that model's default resolution. */
    fun withModel(model: ModelKind): Selection =
        if (model == this.model) this else copy(model = model, resolution = Catalog.defaultResolution(model), dt = null)
}

/** A backend for the picker: enabled when [reason] is null, else disabled with the reason shown. */
data class BackendOption(val backend: Backend, val reason: String?) {
    val available: Boolean get() = reason == null
}

/** Which backends this device can run, and why the others cannot. */
object Backends {
    /**
     * Every backend, in [Catalog.backends] order: the ones [available] lists are enabled; each
     * other one carries [reasonOf]'s reason.
     */
    fun options(available: List<Backend>, reasonOf: (Backend) -> String): List<BackendOption> =
        Catalog.backends.map { b -> BackendOption(b, if (b in available) null else reasonOf(b)) }

    /**
     * Asks the library: `availableBackends()`, and for each backend missing from it the reason
     * its constructor gives (a 4x4 cloth built on it; `GpuUnavailable.reason`).
     */
    fun probe(): List<BackendOption> = options(availableBackends()) { backend ->
        try {
            Simulation(Selection(resolution = "4x4", backend = backend).toSceneConfig()).close()
            "not listed by availableBackends()"
        } catch (e: dev.hooke.HookeException) {
            ScreenError.of(e).message
        }
    }
}
