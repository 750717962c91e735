"""wavefit: smooth, limit-respecting joint trajectories for humanoid robots from marker data.

Numpy in and out, in the C++ library's names::

    import wavefit
    model = wavefit.Model.from_urdf("g1.urdf", "g1_markers.csv")
    markers = wavefit.Markers(positions, labels, rate=120.0)   # (T, M, 3) metres, NaN = gap
    result = wavefit.fit(markers, model, method="wavelet", max_rounds=6)   # wavefit fit's flags
    q = result.trajectory.sample(result.frame_times)            # (T, DOF)

:func:`fit` runs what ``wavefit fit`` runs, and its keywords are that command's flags without the
dashes, in the flags' units (``wavefit fit --help`` documents them, ``wavefit.option_names()``
lists them; ``lambda`` is spelled ``lambda_``). Arrays are in metres, radians and seconds. The fit
runs without the GIL; ``progress`` is called after each round with a dict (round, window,
functions, marker_rms_m, iterations, ...).
"""

import json as _json
import os as _os
import tempfile as _tempfile
import warnings as _warnings

from . import _wavefit
from ._wavefit import Markers, Model, Trajectory, load_trajectory, option_names, registered_terms

__all__ = ["Model", "Markers", "Trajectory", "FitResult", "read_markers", "fit", "load_trajectory",
           "option_names", "registered_terms", "export"]


def read_markers(path, start=0.0, end=-1.0):
    """Reads a .c3d or .trc capture: ``.positions`` (T, M, 3) in metres with NaN for gaps,
    ``.labels``, ``.rate``. ``start``/``end`` keep a time window in seconds from the first frame
    (``end`` < 0: to the last frame). Raises ValueError naming the file for a bad file."""
    return _wavefit.read_markers(_os.fspath(path), start, end)


class FitResult:
    """The result of :func:`fit`: ``trajectory`` (``sample(times, derivative)`` -> (T, DOF)),
    ``report`` (the dict ``wavefit fit`` writes as report.json), ``coefficients`` (active
    functions x DOF; one array per window for a windowed fit), ``rounds``, ``iterations``,
    ``marker_rms_m``, the analyses ``lambda_selection`` (with lambda_="auto", else None),
    ``self_check`` (with self_check > 0), ``uncertainty`` (with uncertainty=True: ``times``,
    ``sigma`` (T, DOF) in rad or m, per-window ``residual_sigma_m`` and
    ``effective_parameters``, ``above_threshold``), ``data_quality`` (counts), ``notes`` (the
    command's progress lines and warnings) and :meth:`export`."""

    def __init__(self, native):
        self._native = native
        self._report = None

    def __getattr__(self, name):
        return getattr(self._native, name)

    @property
    def report(self):
        """report.json of ``wavefit fit`` for this fit, as a dict (made once, on first use)."""
        if self._report is None:
            with _tempfile.TemporaryDirectory(prefix="wavefit-report-") as directory:
                self._native.write_outputs(directory)
                with open(_os.path.join(directory, "report.json")) as file:
                    self._report = _json.load(file)
        return self._report

    def export(self, path, format="unitree_csv", rate=0.0, **kwargs):
        """Writes the trajectory at the frame times, or at ``rate`` Hz when > 0.

        Formats: ``"unitree_csv"`` (root xyz, quaternion xyzw, joints; no header),
        ``"trajectory_csv"`` (``time,<dof names>``; ``derivative=0|1|2``), ``"coefficients_json"``
        (the continuous trajectory, ``wavefit.load_trajectory`` reads it), ``"outputs"`` (every
        file of ``wavefit fit --out=path``, at the fit's own rate unless ``rate`` > 0;
        ``limit_mapping="none"|"scale"`` and ``unitree_csv`` in place of the fit's), ``"gmr_pkl"``
        (GMR's pickle, :func:`wavefit.export.gmr_pkl`). Files are written atomically.
        """
        path = _os.fspath(path)
        if format == "unitree_csv":
            self._native.write_unitree_csv(path, rate, **kwargs)
        elif format == "trajectory_csv":
            self._native.write_trajectory_csv(path, rate, **kwargs)
        elif format == "coefficients_json":
            self._native.write_coefficients_json(path, **kwargs)
        elif format == "outputs":
            self._native.write_outputs(path, rate if rate else None, **kwargs)
        elif format == "gmr_pkl":
            export.gmr_pkl(self, path, rate=rate, **kwargs)
        else:
            raise ValueError("format must be 'unitree_csv', 'trajectory_csv', 'coefficients_json', "
                             "'outputs' or 'gmr_pkl', got %r" % (format,))


def fit(markers, model, method="wavelet", progress=None, **options):
    """Fits the model's joint trajectory to the markers: the whole of ``wavefit fit`` (the same
    library call, core/pipeline/fit_pipeline.h), from the fit through the automatic lambda, the
    self-check, the uncertainty and the data-quality report to the output files.

    ``markers``: :class:`Markers` (from arrays or :func:`read_markers`); their labels are matched
    to the model's markers by name (exact, then case-insensitive, then without a "Subject:"
    prefix); labels no marker takes are ignored with a warning. ``method``: "wavelet" (the
    paper's adaptive wavelets), "bspline" or "sequential" (per-frame IK).

    ``options``: the keywords are the flags of ``wavefit fit`` without their dashes, in the
    flags' units (``wavefit fit --help`` documents each; ``wavefit.option_names()`` lists them):
    e.g. ``max_rounds=2``, ``coarse_level=4``, ``robust_loss="huber"``, ``robust_scale_mm=30``,
    ``window_seconds=1.5``, ``window_overlap_seconds=0.5``, ``max_iterations=20``,
    ``lambda_=1e-10`` (``lambda`` is spelled ``lambda_``; ``**{"lambda": ...}`` works too;
    ``lambda_="auto"`` chooses it per clip), ``self_check=2``, ``uncertainty=True``, ``rate=50``,
    ``out="DIR"`` (write the command's files there), and the options of the registered residual
    terms (``wavefit.registered_terms()``: joint_limits="soft"|"none", limit_weight,
    limit_margin_deg). Booleans must be bool, integers int and numbers numbers; the rest are
    strings. The input files are the objects': pass markers, start and end to
    :func:`read_markers`, model, markerset, scale and link_scales to ``Model.from_urdf``. The
    defaults are those of ``wavefit fit``. A wrong name or value raises ValueError naming the
    keyword; input that cannot be fitted raises ValueError.

    ``progress``: a callable given a dict after every round; an exception it raises stops the fit
    and is raised from here. Ctrl-C (a signal) stops the fit at the end of the current round.
    (Windows fitted in parallel, num_threads > 1, give their rounds as each window is taken in,
    and an error there is raised once the fit ends.) Warnings of the fit (a badly scaled model)
    are Python warnings; every line ``wavefit fit`` would print is in ``result.notes``.
    The result also holds ``lambda_selection``, ``self_check``, ``uncertainty`` (with ``sigma``,
    (T, DOF) on the output times), ``data_quality`` and ``report`` (report.json as a dict).
    """
    native = _wavefit.fit(markers, model, method, progress, options)
    if native.unmatched_labels:
        _warnings.warn("wavefit.fit: %d marker labels not in the model's marker set (ignored): %s"
                       % (len(native.unmatched_labels), ", ".join(native.unmatched_labels)),
                       stacklevel=2)
    for kind, line in native.notes:
        if kind == "warning":
            _warnings.warn("wavefit.fit: " + line, stacklevel=2)
    return FitResult(native)


from . import export  # noqa: E402  (needs FitResult)
