"""hofa for Python: derive, compile, simulate and sweep the modified HOFA control law of a spec.

Every function runs the C++ code of the ``hofa`` command line, so the numbers are the CLI's to
the last digit::

    import hofa
    law = hofa.compile("models/planar_quadrotor.yaml")       # the JIT-compiled law (hofa sim's cache)
    run = hofa.simulate(law, duration=10, rate=1000)           # numpy arrays and the metrics
    u = law.exact_law(run.state[0], law.reference_jets(0.0))  # the law at one point

Spec errors raise :class:`SpecError` (``file``, ``line``, ``column``, ``message``); refused
arguments raise :class:`OptionError`, a ``ValueError``; an array of the wrong shape a
``ValueError`` naming the shape expected. Both errors are :class:`Error`.
"""

from dataclasses import dataclass, field
import json as _json

import numpy as _np


class Error(RuntimeError):
    """What the hofa CLI reports as ``error:``; ``str(error)`` is its diagnostic."""

    def __init__(self, text, file="", line=0, column=0, message=""):
        super().__init__(text)
        self.file, self.line, self.column, self.message = file, line, column, message or text


class SpecError(Error):
    """A spec (or another file) is at fault: ``file:line:col: error: message`` (line 0: the whole file)."""


class OptionError(Error, ValueError):
    """The call's arguments are refused (an option's value, a combination); the message names
    the option by its keyword."""


from . import _hofa  # noqa: E402  (the classes above are what it raises)

_hofa._set_errors(SpecError, OptionError)
Law = _hofa.Law
default_guard_margin = _hofa.default_guard_margin
has_mujoco = _hofa.has_mujoco  # whether plant="mujoco" can fly a spec's MJCF model (libmujoco-dev at build time)


# Every call that derives takes the CLI's budget: time_limit seconds (default 60) and size_limit
# nodes an expression may have (default 200000). Past the time limit and a grace, a derivation
# stuck inside GiNaC ends the process, as it ends the CLI (docs/design.md §3).
def _budget(time_limit, size_limit):
    return dict(time_limit=time_limit, size_limit=size_limit)


def check(path, time_limit=None, size_limit=None, plant=None):
    """Every structural check of ``hofa check``; the derivation summary as a dict. With
    ``plant="mujoco"``, ``hofa check --plant mujoco`` instead: the spec's dynamics against its
    MJCF model, as a dict of ``largest_relative_difference``, the ``acceleration`` where it is,
    with its ``state`` and ``input``, and ``text``, the CLI's line (a difference past 1e-6 raises
    :class:`SpecError` at the coordinate's mapping)."""
    if plant not in (None, "mujoco"):
        message = f'plant must be None or "mujoco", got {plant!r}'
        raise OptionError("error: " + message, message=message)
    check_spec = _hofa.check_mujoco if plant == "mujoco" else _hofa.check
    return check_spec(str(path), _budget(time_limit, size_limit))


def derive(path, out_dir=None, target="cpp", precision="double", name=None, time_limit=None, size_limit=None):
    """``hofa derive``: writes ``out_dir/<model>/`` (default, as the CLI: ``generated``, or
    ``generated/c`` / ``generated/c_float`` for ``target="c"``) and returns the derivation summary,
    with ``"written"``, the directory written."""
    return _hofa.derive(str(path), "" if out_dir is None else str(out_dir), target, precision, name or "",
                        _budget(time_limit, size_limit))


def compile(path, time_limit=None, size_limit=None):  # noqa: A001  (the name the lab knows it by)
    """The law of the spec compiled by hofa's cache (the one ``hofa sim`` uses) and loaded."""
    return _hofa.compile(str(path), _budget(time_limit, size_limit))


@dataclass
class Simulation:
    """One controller's closed loop: rows are the instants ``t``; ``metrics`` is that run's
    ``hofa sim --json`` (``outputs``, ``guard_activations``, and where they apply
    ``diverged_at``, ``smallest_divisor``, ``saturated_fraction``, ``authority_lost``,
    ``actuators``, ``contact``); ``controls``, with the MJCF plant, each actuator's control as the
    mixer computed it at each instant (the CSV's ``NAME_control`` columns), else None."""

    t: _np.ndarray
    state: _np.ndarray
    input: _np.ndarray
    output: _np.ndarray
    linear_output: _np.ndarray
    reference: _np.ndarray
    metrics: dict = field(repr=False)
    controls: _np.ndarray = field(default=None, repr=False)

    @property
    def diverged_at(self):
        """The time the run diverged at, or None."""
        return self.metrics.get("diverged_at")


def simulate(law, duration=None, rate=1000, continuous=False, controller="hofa", guard_margin=None, plant=None,
             noise=None, seed=0, delay=0, disturbance=None, measure="", observer=False, reference=None, bandwidth=None,
             characteristic=None, limits="allocate"):
    """``hofa sim`` of one controller (``"hofa"``, ``"paper"``, ``"pid"`` or ``"linear"``).

    ``duration`` defaults to the spec's, else 10 s; ``plant`` maps parameters to the plant's own
    values (or is ``"mujoco"``: the spec's MJCF model is the plant), ``noise`` is a sigma for every
    state entry or a dict by name, ``disturbance`` maps a
    coordinate to an acceleration in t (text); ``delay`` is in seconds; ``measure="coordinates"``
    or ``observer=True`` make the controller read q only. ``reference`` maps an output to samples
    ``(t, values)``, 1-D arrays of one length (4 or more, t increasing): the output follows the
    interpolating spline through them, the one a ``reference: {csv: FILE, column: NAME}`` of the
    same numbers gives; the outputs not named keep the spec's references. ``bandwidth`` maps an
    output to a bandwidth in rad/s and ``characteristic`` to a polynomial in s (text): that loop's
    design for this run, as ``--bandwidth`` and ``--characteristic`` give it. ``limits`` is how
    the law meets the spec's limits, as ``--limits`` says: ``"allocate"``, ``"saturate"`` or
    ``"clip"``. The law is not compiled again. Returns a :class:`Simulation`."""
    result = _hofa.simulate(law, str(controller), dict(
        duration=duration, rate=rate, continuous=continuous,
        guard_margin=default_guard_margin if guard_margin is None else guard_margin,
        plant=plant or {}, noise=noise, seed=seed, delay=delay, disturbance=disturbance or {}, measure=measure or "",
        observer=observer, reference=reference, bandwidth=bandwidth or {}, characteristic=characteristic or {},
        limits=limits or ""))
    return Simulation(result["t"], result["state"], result["input"], result["output"], result["linear_output"],
                      result["reference"], _json.loads(result["json"]), result.get("controls"))


def sweep(path, trials=100, mismatch=0.0, noise=0.0, start=None, delay=0.0, measure="", observer=False, baseline=None,
          seed=0, jobs=1, tolerance=None, relative_tolerance=10, window=None, rate=1000, duration=None,
          guard_margin=None, client=None, chunks=None, time_limit=None, size_limit=None, bandwidth=None,
          characteristic=None, plant=None, limits="allocate"):
    """``hofa sweep``: Monte Carlo trials; the summary of ``--json`` as a dict.

    ``mismatch`` is a fraction for every parameter the dynamics read but gravity, or a dict of
    fractions by parameter name (``{"g": 0.1}``), as ``--mismatch`` gives them; ``noise`` a sigma for
    every state entry or a dict by name, as :func:`simulate`'s. ``tolerance`` is the steady RMS
    bound of a successful trial in the outputs' units (default 0.05 beyond what the assigned loop
    itself leaves), ``relative_tolerance`` the
    factor of the relative figure (``relative_success_rate``), ``window`` ``"START:END"`` the
    seconds the steady RMS takes (default the second half), as ``--tolerance``,
    ``--relative-tolerance`` and ``--window`` give them.

    With a ``dask.distributed`` client the trials run on its cluster in ``chunks`` deterministic
    shards (default: 4 per worker, at most one per trial), merged as ``hofa sweep merge`` does:
    the summary is the local run's exactly. The workers read the spec at ``path`` and compile the
    law into their own cache (``HOFA_CACHE_DIR``): the spec must be at that path for each of them
    (a shared file system, or the same checkout). ``bandwidth`` and ``characteristic`` are
    :func:`simulate`'s; ``plant`` maps parameters of the spec's ``plant:`` section to values, as
    ``--plant NAME=VALUE``, or is ``"mujoco"``, as ``--plant mujoco`` (the spec's MJCF model, whose
    files the workers then read at their paths too); ``limits`` is :func:`simulate`'s."""
    options = dict(trials=trials, mismatch=mismatch, noise=noise, start=start, delay=delay, measure=measure or "",
                   plant=plant or {},
                   observer=observer, baseline=baseline or "", seed=seed, jobs=jobs, tolerance=tolerance,
                   relative_tolerance=relative_tolerance, window=window or "", rate=rate,
                   duration=duration, guard_margin=default_guard_margin if guard_margin is None else guard_margin,
                   bandwidth=bandwidth or {}, characteristic=characteristic or {}, limits=limits or "",
                   **_budget(time_limit, size_limit))
    path = str(path)
    if client is None:
        return _json.loads(_hofa.sweep(path, options, ""))
    shards = _cluster_shards(path, options, client, chunks, trials)
    texts = client.gather(client.map(_shard, [path] * len(shards), [options] * len(shards), shards, pure=False))
    return _json.loads(_hofa.merge([(f"shard {k + 1}/{len(shards)}", text) for k, text in enumerate(texts)]))


def _cluster_shards(path, options, client, chunks, trials):
    """The shards ``"K/N"`` a cluster runs: ``chunks`` of them (default: 4 per worker, at most one
    per trial), after the options are checked, the spec derived and its law (in the form the
    workers will use) compiled into the cache here, before anything is sent."""
    _hofa.prepare_sweep(path, options)
    if chunks is None:
        chunks = min(4 * max(1, len(client.scheduler_info()["workers"])), trials)
    if isinstance(chunks, bool) or not isinstance(chunks, int) or not 1 <= chunks <= trials:
        message = f"chunks must be a whole number from 1 to trials ({trials}), got {chunks!r}"
        raise OptionError("error: " + message, message=message)
    return [f"{k}/{chunks}" for k in range(1, chunks + 1)]


def tune(path, trials=100, mismatch=0.0, noise=0.0, start=None, delay=0.0, measure="", observer=False, seed=0, jobs=1,
         tolerance=None, relative_tolerance=10, window=None, rate=1000, duration=None, guard_margin=None,
         bandwidths=None, shapes=None, passes=2, client=None, chunks=None, time_limit=None, size_limit=None, plant=None,
         limits="allocate"):
    """``hofa tune``: the designs tried and the chosen ``control:`` section (``"control"``, YAML
    to paste), the dict of ``--json``.

    The trial options are :func:`sweep`'s; ``bandwidths`` maps an output to ``(low, high,
    count)``, ``shapes`` lists the shapes tried, as ``--bandwidths`` and ``--shapes`` give them.
    Each design's trials run as a :func:`sweep` of them: here, or with a ``dask.distributed``
    client on its cluster in ``chunks`` deterministic shards (default: 4 per worker, at most one
    per trial); the result is the same either way."""
    options = dict(trials=trials, mismatch=mismatch, noise=noise, start=start, delay=delay, measure=measure or "",
                   plant=plant or {}, observer=observer, baseline="", seed=seed, jobs=jobs, tolerance=tolerance,
                   relative_tolerance=relative_tolerance, window=window or "", rate=rate, duration=duration,
                   guard_margin=default_guard_margin if guard_margin is None else guard_margin, bandwidths=bandwidths,
                   shapes=shapes, passes=passes, limits=limits or "", **_budget(time_limit, size_limit))
    path = str(path)
    if client is None:
        def evaluate(bandwidth, shape):
            return [_hofa.sweep(path, dict(options, bandwidth=bandwidth, shape=shape), "1/1")]
    else:
        shards = _cluster_shards(path, options, client, chunks, trials)

        def evaluate(bandwidth, shape):
            designed = dict(options, bandwidth=bandwidth, shape=shape)
            return client.gather(client.map(_shard, [path] * len(shards), [designed] * len(shards), shards, pure=False))
    return _json.loads(_hofa.tune(path, options, evaluate))


def _shard(path, options, shard):
    """A cluster task: the records of one shard (``hofa sweep --shard K/N --json``), as text."""
    return _hofa.sweep(path, options, shard)


__all__ = ["Error", "SpecError", "OptionError", "Law", "Simulation", "check", "derive", "compile", "simulate", "sweep"]
