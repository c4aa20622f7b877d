package dev.hooke.core

import dev.hooke.Backend
import dev.hooke.GlobalSolve
import dev.hooke.Integrator
import dev.hooke.MethodChoice
import dev.hooke.MethodGoal
import dev.hooke.ModelKind
import dev.hooke.SceneConfig
import dev.hooke.Scheme
import dev.hooke.Simulation
import dev.hooke.allIntegrators
import dev.hooke.availableBackends
import dev.hooke.integratorLabel
import dev.hooke.integratorName
import dev.hooke.projectiveSchemes
import dev.hooke.schemeName

/** What the pickers offer, named as the `hooke` command spells them. */
object Catalog {
    val models: List<ModelKind> = ModelKind.entries
    val integrators: List<Integrator> = allIntegrators()
    val backends: List<Backend> = Backend.entries
    val goals: List<MethodGoal> = MethodGoal.entries
    val schemes: List<Scheme> = projectiveSchemes()

    /** Local/global iterations per projective step offered by the picker. */
    val iterations: List<UInt> = listOf(1u, 2u, 5u, 10u, 20u, 50u)

    /** The global solves [model] can use: multigrid needs the cloth's regular grid. */
    fun globalSolves(model: ModelKind): List<GlobalSolve> =
        GlobalSolve.entries.filter { it != GlobalSolve.MULTIGRID || model == ModelKind.CLOTH }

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

    fun name(integrator: Integrator): String = integratorName(integrator)

    /** A label for pickers and tables ("semi-implicit Euler", ...). */
    fun label(integrator: Integrator): String = integratorLabel(integrator)

    fun name(backend: Backend): String = backend.name.lowercase().replace('_', '-')

    fun name(scheme: Scheme): String = schemeName(scheme)

    fun name(solve: GlobalSolve): String = solve.name.lowercase()

    fun name(goal: MethodGoal): String = when (goal) {
        MethodGoal.ACCURATE -> "Accurate"
        MethodGoal.REAL_TIME -> "Real time"
    }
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
    /** Projective dynamics' settings; null: the library's default. */
    val scheme: Scheme? = null,
    val globalSolve: GlobalSolve? = null,
    val iterations: UInt? = null,
    val anderson: Boolean? = null,
    /** What a newly picked model or size opens with: the method table's choice for this goal. */
    val goal: MethodGoal = MethodGoal.REAL_TIME,
) {
    fun toSceneConfig(): SceneConfig = SceneConfig(
        model = model,
        resolution = resolution,
        integrator = integrator,
        backend = backend,
        threads = threads,
        dt = dt,
        scheme = scheme,
        globalSolve = globalSolve,
        iterations = iterations,
        anderson = anderson,
    )

    /**
     * The same scene on a new model, at that model's default resolution (a multigrid solve,
     * which only the cloth can use, back to the default).
     */
    fun withModel(model: ModelKind): Selection =
        if (model == this.model) {
            this
        } else {
            copy(
                model = model,
                resolution = Catalog.defaultResolution(model),
                dt = null,
                globalSolve = globalSolve?.takeIf { it in Catalog.globalSolves(model) },
            )
        }

    /** This selection running [choice]: its integrator, projective settings and time step. */
    fun withMethod(choice: MethodChoice): Selection = copy(
        integrator = choice.integrator,
        scheme = choice.scheme,
        globalSolve = choice.globalSolve,
        iterations = choice.iterations,
        anderson = choice.anderson,
        dt = choice.dt,
    )

    /** Whether this selection runs [choice] as published (so its errors describe what is on screen). */
    fun runs(choice: MethodChoice): Boolean = this == withMethod(choice)

    /** Whether the two differ in projective dynamics' settings. */
    fun projectiveDiffers(other: Selection): Boolean =
        scheme != other.scheme || globalSolve != other.globalSolve || iterations != other.iterations || anderson != other.anderson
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
