"""The exported file set of a discrete controller: npz, JSON, C header and code, test vector.

Files (names fixed, so a build script can rely on them)::

    K_d.npz            A, B, C, D, input_names, output_names, dt (scalar, s), meta
    K_d.json           the same state-space, the second-order sections of every channel, meta
    aris_ctl_controller.h   sizes, dt, names; A, B, C, D and the sections in double and float
    aris_ctl_controller.c   reference implementation: state-space step (double, float) and
                            section cascades per SISO channel summed per output (double, float);
                            with -DARIS_CTL_SELFTEST a main() that replays test_vector.csv
    test_vector.csv    k, the controller inputs y_k, the expected outputs u_k (double simulation
                       of the state-space from x_0 = 0)
    manifest.json      what was exported, from what, and the checks made

MIMO controllers: the state-space form is the implementation (one matrix step per sample,
x_{k+1} = A x_k + B y_k, u_k = C x_k + D y_k, with u_k computed before the update). The
sections per (output, input) channel are given too; summing the channel cascades of an output
gives the same u. Single precision: the state-space coefficients are the ones to fly; direct-form
sections with poles at f << f_s are sensitive to coefficient rounding ([1]_ sec. 6.9), which the
manifest reports (``sos_float_max_relative_error``).

The set is written into a temporary folder beside the target and renamed into place (a
previous folder of the same name is replaced only after the new set is complete).

References
----------
.. [1] Oppenheim, Schafer, *Discrete-Time Signal Processing*, 3rd ed., sec. 6.9.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.errors import ConfigError
from ..core.signals import from_ct, from_ct_list

HEADER = "aris_ctl_controller.h"
# Relative response error above which a form (single-precision sections or state space, or
# the double sections) is reported unusable (the state-space form is then the one to fly,
# module docstring; neither at a rate that puts the poles within float resolution of z = 1)
FLOAT_USABLE = 1e-2
SOURCE = "aris_ctl_controller.c"
VECTOR = "test_vector.csv"
VECTOR_ROWS = 1000    # samples of the test vector
VECTOR_GROWTH = 1e6   # an unstable controller's free response grows at most this much in it
FILE_NAMES = ("K_d.npz", "K_d.json", HEADER, SOURCE, VECTOR, "manifest.json")  # file_set's
SET_KIND = "export"   # the set_kind of its manifest (aris_ctl.core.fileset.publish_set)


def vector_samples(kd, samples: int = VECTOR_ROWS) -> int:
    """Rows of the test vector: ``samples``, or for a controller with poles outside the unit
    circle the first rows over which its free response grows by at most VECTOR_GROWTH
    (|z|^k <= 1e6), so that every expected output is finite and meaningful in float."""
    from .flight import UNSTABLE_Z, max_abs_pole

    zmax = max_abs_pole(kd)
    if zmax <= UNSTABLE_Z:
        return samples
    return int(min(samples, max(2, np.floor(np.log(VECTOR_GROWTH) / np.log(zmax)))))


def test_vector(kd, samples: int = VECTOR_ROWS, seed: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """(y, u): a deterministic input (steps, a chirp-like sum of sines, noise) and the response
    (cut to :func:`vector_samples` rows for an unstable controller).

    Raises
    ------
    ConfigError
        The response overflows double precision all the same (entries of ~1e100).
    """
    samples = vector_samples(kd, samples)
    rng = np.random.default_rng(seed)
    k = np.arange(samples)
    y = 0.5 * rng.standard_normal((samples, kd.ninputs))
    y += np.sin(2 * np.pi * np.outer(k, 1 + np.arange(kd.ninputs)) / 97.0)
    y[samples // 4:] += 1.0
    a, b, c, d = (np.atleast_2d(np.asarray(m, float)) for m in (kd.A, kd.B, kd.C, kd.D))
    x = np.zeros(kd.nstates)
    u = np.zeros((samples, kd.noutputs))
    with np.errstate(all="ignore"):   # an overflow is refused below, not printed
        for i in range(samples):
            u[i] = (c @ x if kd.nstates else 0.0) + d.reshape(kd.noutputs, kd.ninputs) @ y[i]
            if kd.nstates:
                x = a @ x + b @ y[i]
    if not np.isfinite(u).all():
        raise ConfigError("CONTROLLER", "its test vector overflows double precision (the "
                          "controller's coefficients are too large to step in double)")
    return y, u


def _arr(values, fmt: str) -> str:
    flat = np.asarray(values, float).ravel()
    if flat.size == 0:
        flat = np.zeros(1)
    items = [fmt % v for v in flat]
    rows = [", ".join(items[i:i + 6]) for i in range(0, len(items), 6)]
    return "{\n    " + ",\n    ".join(rows) + "}"


def c_header(kd, sections, tag: str) -> str:
    """The C header: sizes, names, A B C D and the sections in double and single precision."""
    nx, ni, no = kd.nstates, kd.ninputs, kd.noutputs
    starts = np.cumsum([0] + [len(ch.sos) for ch in sections])
    sos = np.vstack([ch.sos for ch in sections])
    lines = [f"/* {tag} -- generated by aris-ctl export; do not edit. */",
             "#ifndef ARIS_CTL_CONTROLLER_H", "#define ARIS_CTL_CONTROLLER_H", "",
             f"#define ARIS_CTL_NX {nx}", f"#define ARIS_CTL_NIN {ni}",
             f"#define ARIS_CTL_NOUT {no}", f"#define ARIS_CTL_NSOS {len(sos)}",
             f"#define ARIS_CTL_DT {kd.dt!r} /* s */", "",
             "/* inputs (measurements): " + ", ".join(from_ct_list(kd.input_labels)) + " */",
             "/* outputs (coil currents, A): " + ", ".join(from_ct_list(kd.output_labels))
             + " */",
             "/* channel (i, j) = output i, input j: sections SOS_START[i*NIN+j] .. "
             "SOS_START[i*NIN+j+1]-1, rows b0 b1 b2 a0 a1 a2 */",
             f"static const int ARIS_CTL_SOS_START[{len(starts)}] = "
             + "{" + ", ".join(str(int(s)) for s in starts) + "};"]
    mats = (("A", kd.A, nx * nx), ("B", kd.B, nx * ni), ("C", kd.C, no * nx),
            ("D", kd.D, no * ni), ("SOS", sos, sos.size))
    for kind, ctype, fmt in (("D", "double", "%.17e"), ("F", "float", "%.9ef")):
        for name, m, size in mats:
            lines.append(f"static const {ctype} ARIS_CTL_{name}_{kind}[{max(size, 1)}] = "
                         f"{_arr(m, fmt)};")
    lines += ["", "typedef struct { double x[ARIS_CTL_NX > 0 ? ARIS_CTL_NX : 1]; } "
              "aris_ctl_ss_d;",
              "typedef struct { float x[ARIS_CTL_NX > 0 ? ARIS_CTL_NX : 1]; } aris_ctl_ss_f;",
              "typedef struct { double w[ARIS_CTL_NSOS][2]; } aris_ctl_sos_d;",
              "typedef struct { float w[ARIS_CTL_NSOS][2]; } aris_ctl_sos_f;",
              "void aris_ctl_ss_step_d(aris_ctl_ss_d *s, const double *y, double *u);",
              "void aris_ctl_ss_step_f(aris_ctl_ss_f *s, const float *y, float *u);",
              "void aris_ctl_sos_step_d(aris_ctl_sos_d *s, const double *y, double *u);",
              "void aris_ctl_sos_step_f(aris_ctl_sos_f *s, const float *y, float *u);",
              "", "#endif", ""]
    return "\n".join(lines)


_STEP = """
void aris_ctl_ss_step_@S(aris_ctl_ss_@S *s, const @T *y, @T *u)
{
    /* u_k = C x_k + D y_k, then x_{k+1} = A x_k + B y_k */
    int i, j;
    @T xn[ARIS_CTL_NX > 0 ? ARIS_CTL_NX : 1];
    for (i = 0; i < ARIS_CTL_NOUT; ++i) {
        @T acc = 0;
        for (j = 0; j < ARIS_CTL_NX; ++j) acc += ARIS_CTL_C_@K[i * ARIS_CTL_NX + j] * s->x[j];
        for (j = 0; j < ARIS_CTL_NIN; ++j) acc += ARIS_CTL_D_@K[i * ARIS_CTL_NIN + j] * y[j];
        u[i] = acc;
    }
    for (i = 0; i < ARIS_CTL_NX; ++i) {
        @T acc = 0;
        for (j = 0; j < ARIS_CTL_NX; ++j) acc += ARIS_CTL_A_@K[i * ARIS_CTL_NX + j] * s->x[j];
        for (j = 0; j < ARIS_CTL_NIN; ++j) acc += ARIS_CTL_B_@K[i * ARIS_CTL_NIN + j] * y[j];
        xn[i] = acc;
    }
    for (i = 0; i < ARIS_CTL_NX; ++i) s->x[i] = xn[i];
}

void aris_ctl_sos_step_@S(aris_ctl_sos_@S *s, const @T *y, @T *u)
{
    /* each channel: cascade of direct-form II transposed biquads; u_i = sum_j channel(i, j) */
    int i, j, q;
    for (i = 0; i < ARIS_CTL_NOUT; ++i) {
        u[i] = 0;
        for (j = 0; j < ARIS_CTL_NIN; ++j) {
            int c = i * ARIS_CTL_NIN + j;
            @T v = y[j];
            for (q = ARIS_CTL_SOS_START[c]; q < ARIS_CTL_SOS_START[c + 1]; ++q) {
                const @T *k = &ARIS_CTL_SOS_@K[6 * q];
                @T out = (k[0] * v + s->w[q][0]) / k[3];
                s->w[q][0] = k[1] * v - k[4] * out + s->w[q][1];
                s->w[q][1] = k[2] * v - k[5] * out;
                v = out;
            }
            u[i] += v;
        }
    }
}
"""

_SELFTEST = r"""
#ifdef ARIS_CTL_SELFTEST
#include <stdio.h>
#include <string.h>
#include <math.h>
static void track(double *err, const double *u, const double *ue)
{
    int i;
    for (i = 0; i < ARIS_CTL_NOUT; ++i)
        if (fabs(u[i] - ue[i]) > *err) *err = fabs(u[i] - ue[i]);
}
static void widen(double *u, const float *uf)
{
    int i;
    for (i = 0; i < ARIS_CTL_NOUT; ++i) u[i] = uf[i];
}
int main(int argc, char **argv)
{
    /* replay test_vector.csv: print the largest |u - u_expected| of each implementation */
    static aris_ctl_ss_d sd; static aris_ctl_ss_f sf;
    static aris_ctl_sos_d qd; static aris_ctl_sos_f qf;
    static char line[1 << 20];
    double y[ARIS_CTL_NIN], ue[ARIS_CTL_NOUT], u[ARIS_CTL_NOUT];
    float yf[ARIS_CTL_NIN], uf[ARIS_CTL_NOUT];
    double err[4] = {0, 0, 0, 0}, umax = 0;
    int i, rows = 0;
    FILE *fp = fopen(argc > 1 ? argv[1] : "test_vector.csv", "r");
    if (!fp || !fgets(line, sizeof line, fp)) { fprintf(stderr, "no test vector\n"); return 2; }
    while (fgets(line, sizeof line, fp)) {
        char *p = strtok(line, ",");
        for (i = 0; i < ARIS_CTL_NIN; ++i) {
            p = strtok(NULL, ",");
            y[i] = atof(p);
            yf[i] = (float)y[i];
        }
        for (i = 0; i < ARIS_CTL_NOUT; ++i) {
            p = strtok(NULL, ",");
            ue[i] = atof(p);
            if (fabs(ue[i]) > umax) umax = fabs(ue[i]);
        }
        aris_ctl_ss_step_d(&sd, y, u);
        track(&err[0], u, ue);
        aris_ctl_ss_step_f(&sf, yf, uf);
        widen(u, uf);
        track(&err[1], u, ue);
        aris_ctl_sos_step_d(&qd, y, u);
        track(&err[2], u, ue);
        aris_ctl_sos_step_f(&qf, yf, uf);
        widen(u, uf);
        track(&err[3], u, ue);
        ++rows;
    }
    fclose(fp);
    printf("rows %d max_abs_u %.9g ss_double %.9g ss_float %.9g sos_double %.9g "
           "sos_float %.9g\n", rows, umax, err[0], err[1], err[2], err[3]);
    return 0;
}
#endif
"""


def c_source(tag: str) -> str:
    """The reference implementation (double and float instances of one template)."""
    body = "".join(_STEP.replace("@S", s).replace("@T", t).replace("@K", k)
                   for s, t, k in (("d", "double", "D"), ("f", "float", "F")))
    return (f"/* {tag} -- generated by aris-ctl export. Reference implementation, C89. */\n"
            f'#include <stdlib.h>\n#include "{HEADER}"\n' + body + _SELFTEST)


def vector_csv(y: np.ndarray, u: np.ndarray, inputs, outputs) -> str:
    header = ",".join(["k"] + list(inputs) + list(outputs))
    rows = [",".join([str(i)] + [repr(float(v)) for v in np.concatenate([y[i], u[i]])])
            for i in range(len(y))]
    return header + "\n" + "\n".join(rows) + "\n"


def controller_json(kd, sections, meta: dict) -> dict:
    return {"dt": kd.dt, "sample_rate_hz": 1.0 / kd.dt,
            "input_names": from_ct_list(kd.input_labels),
            "output_names": from_ct_list(kd.output_labels),
            "state_space": {k: np.atleast_2d(np.asarray(getattr(kd, k), float)).tolist()
                            for k in "ABCD"},
            "sos": [{"output": from_ct(ch.output), "input": from_ct(ch.input),
                     "sections": np.asarray(ch.sos, float).tolist()} for ch in sections],
            "meta": meta}


def check_targets(out_dir, inputs) -> Path:
    """``out_dir`` as a Path, once no file of the set (:data:`FILE_NAMES`) is an input and
    the folder holds no other kind of set; the folder may hold inputs of other names.

    Parameters
    ----------
    out_dir : path
        The folder of the set (``-o``).
    inputs : iterable of (label, path)
        The command's input files.

    Raises
    ------
    ConfigError
        (``-o``) a file of the set is an input, the folder is an existing file or an input,
        or its ``manifest.json`` is another kind of set's.
    """
    from ..core.fileset import check_outputs

    out = Path(out_dir)
    check_outputs(files=[("-o", out / name) for name in FILE_NAMES], folders=[("-o", out)],
                  inputs=inputs,
                  sets=[("-o", out / "manifest.json", SET_KIND)])
    return out


def publish(out_dir, files: dict[str, bytes | str], info: dict | None = None,
            inputs=()) -> list[str]:
    """Write ``files`` (name -> content) into ``out_dir`` as one set (``publish_set``, of kind
    ``export``; ``inputs``: the command's (label, path) input files, never touched).

    ``manifest.json`` in ``files`` (what was exported and the checks made) is merged into the
    set's manifest, which names every member with its SHA-256 and is written last.
    """
    from ..core.fileset import publish_set

    out = Path(out_dir)
    meta = dict(info or {})
    members = {}
    for name, content in files.items():
        if name == "manifest.json":
            meta.update(json.loads(content))
        else:
            members[out / name] = content
    with publish_set(list(members), out / "manifest.json", meta, SET_KIND, inputs) as staged:
        for path, content in members.items():
            mode = "wb" if isinstance(content, bytes) else "w"
            with open(staged.stage(path), mode) as handle:
                handle.write(content)
    return [str(p) for p in members] + [str(out / "manifest.json")]


def npz_bytes(kd, meta: dict) -> bytes:
    """The discrete controller .npz (the usual arrays and names plus scalar ``dt``)."""
    import io

    buf = io.BytesIO()
    np.savez(buf, A=np.asarray(kd.A, float), B=np.asarray(kd.B, float),
             C=np.asarray(kd.C, float), D=np.asarray(kd.D, float),
             input_names=np.array(from_ct_list(kd.input_labels)),
             output_names=np.array(from_ct_list(kd.output_labels)),
             dt=np.array(float(kd.dt)), meta=np.array(json.dumps(meta, default=float)))
    return buf.getvalue()


def rounded(kd, dtype=np.float32):
    """``kd`` with its coefficients rounded to ``dtype`` (what the float C code uses)."""
    import control as ct

    q = [np.asarray(np.asarray(m, float).astype(dtype), float) for m in (kd.A, kd.B, kd.C, kd.D)]
    return ct.ss(*q, kd.dt, inputs=list(kd.input_labels), outputs=list(kd.output_labels))


def precision_report(kd, sections, points: int = 400) -> dict:
    """Largest relative response error, on a log grid to Nyquist, of the float state-space,
    the double sections and the float sections against the double state-space.

    Relative per frequency (:func:`~aris_ctl.digital.discretize.relative_errors`): to the
    response where the controller acts and to -60 dB of its peak elsewhere.
    """
    from ..core.fastfreq import freqresp
    from .discretize import relative_errors
    from .sections import ChannelSections, sections_response

    f = np.geomspace(1e-3, 0.5 / kd.dt * (1 - 1e-6), points)
    z = np.exp(2j * np.pi * f * kd.dt)
    h = freqresp(kd.A, kd.B, kd.C, kd.D, z)
    def rel(hq):   # a response that over- or underflowed (poles within 1e-7 of z = 1 in
        if not np.isfinite(hq).all():   # float at a MHz rate) is no response at all
            return np.inf
        return float(np.max(relative_errors(h, hq)))

    k32 = rounded(kd)
    s32 = [ChannelSections(c.output, c.input, c.sos.astype(np.float32).astype(float))
           for c in sections]
    outs, ins = kd.output_labels, kd.input_labels
    with np.errstate(all="ignore"):   # an overflowing float response is rel's inf
        sos_float = rel(sections_response(s32, outs, ins, z))
        ss_float = rel(freqresp(k32.A, k32.B, k32.C, k32.D, z))
        sos_double = rel(sections_response(sections, outs, ins, z))
    return {"ss_float_max_relative_error": ss_float,
            "ss_float_usable": bool(ss_float < FLOAT_USABLE),
            "sos_double_max_relative_error": sos_double,
            # sections whose double response misses the state space's are not to be flown
            "sos_double_usable": bool(sos_double < FLOAT_USABLE),
            "sos_float_max_relative_error": sos_float,
            "sos_float_usable": bool(sos_float < FLOAT_USABLE),
            "grid_hz": [float(f[0]), float(f[-1]), points]}


def file_set(kd, sections, meta: dict, tag: str) -> dict[str, bytes | str]:
    """Every file of the set (module docstring), name -> content."""
    y, u = test_vector(kd)
    names_in, names_out = from_ct_list(kd.input_labels), from_ct_list(kd.output_labels)
    return {"K_d.npz": npz_bytes(kd, meta),
            "K_d.json": json.dumps(controller_json(kd, sections, meta), indent=1,
                                   default=float) + "\n",
            HEADER: c_header(kd, sections, tag), SOURCE: c_source(tag),
            VECTOR: vector_csv(y, u, names_in, names_out),
            "manifest.json": json.dumps(meta, indent=2, default=float) + "\n"}
