"""``pm-dhj show`` and ``pm-dhj sweep --meshcat``: Meshcat views coloured by cond(J_dh)."""
import numpy as np

from .commands import subcommand
from .engines import default_selection, pose_vector, require_reachable, resolve_model
from .errors import InputError
from .pipeline import evaluate
from .units import parse_pose


def add_parsers(sub):
    show = sub.add_parser("show", help="Meshcat view of the PM at a pose, platform coloured by cond(J_dh)")
    show.add_argument("--model", default=None, help="closed-loop URDF (default: bundled 2PUS-2PRS)")
    show.add_argument("--pose", required=True, help="e.g. y=0,z=150mm,rx=20deg,ry=-30deg")
    show.add_argument("--selection", default=None)
    show.add_argument("--html", default=None, help="write a self-contained page instead of serving")
    show.add_argument("--cond-range", default="1:1000", help="colour bar range LOW:HIGH (log scale)")


def parse_cond_range(text):
    try:
        low, high = (float(v) for v in text.split(":"))
    except ValueError:
        raise InputError(f"--cond-range: {text!r} is not LOW:HIGH") from None
    if not 0 < low < high:
        raise InputError(f"--cond-range: need 0 < LOW < HIGH, got {text!r}")
    from .viewer import ColorScale

    return ColorScale(low, high)


def _deliver(window_builder, legend, html_path, what):
    """Write ``html_path`` from a recorded scene, or serve it live until interrupted."""
    from .viewer import LocalMeshcatServer, RecordingWindow, serve_until_interrupted, write_html

    if html_path:
        window = RecordingWindow()
        window_builder(window)
        write_html(html_path, window, legend)
        print(f"wrote {html_path} (self-contained; open it in a browser, also offline from file://)")
        return
    with LocalMeshcatServer(legend=legend) as server:
        window_builder(server.window)
        serve_until_interrupted(server, f"meshcat viewer ({what}): {server.web_url}\n"
                                        f"meshcat server pid {server.process.pid}; Ctrl-C to stop")


@subcommand("show")
def run_show(args):
    from .loader import load
    from .viewer import draw_pose, legend_html

    scale = parse_cond_range(args.cond_range)
    clm = load(resolve_model(args.model))
    pose = pose_vector(parse_pose(args.pose), "m")
    ev = evaluate(clm, pose[None], args.selection or default_selection(clm))
    require_reachable(ev)
    cond, status = float(ev.cond_Jdh[0]), str(ev.status[0])
    note = f"pose {args.pose}; selection {ev.selection.spec}"
    legend = legend_html(scale, "cond(J_dh)", cond, status, note)
    q = ev.state.configurations[0]
    print(f"cond(J_dh) = {cond:.6g} ({status})", flush=True)
    _deliver(lambda window: draw_pose(clm, window, q, cond, status, scale), legend, args.html, "pose")


def _sweep_frames(result, max_frames):
    """Poses of the animation: the middle z slice of the first y, in grid (serpentine) order."""
    g = result.grid
    iz = len(g.z) // 2
    order = [(irx, iry) for irx in range(len(g.rx))
             for iry in (range(len(g.ry)) if irx % 2 == 0 else reversed(range(len(g.ry))))]
    step = max(1, int(np.ceil(len(order) / max_frames)))
    picked = order[::step]
    poses = np.array([[0.0, g.y[0], g.z[iz], g.rx[a], g.ry[b], 0.0] for a, b in picked])
    return [(0, iz, a, b) for a, b in picked], poses


def _cloud(result, unit, arm=0.3):
    """One point per visited pose: the platform normal's tip at ``arm`` above the centre (m)."""
    from .rotations import euler_xyz_to_matrix

    g = result.grid
    y, z, rx, ry = np.meshgrid(g.y, g.z, g.rx, g.ry, indexing="ij")
    rot = euler_xyz_to_matrix(rx, ry, 0.0)
    points = np.stack([np.zeros_like(y), y, z], axis=-1) + arm * rot[..., :, 2]
    d = result.data[unit]
    return points.reshape(-1, 3), d["cond_Jdh"].reshape(-1), d["status"].reshape(-1)


def show_sweep(result, args):
    from .loader import load
    from .viewer import ColorScale, draw_sweep, legend_html

    clm = load(resolve_model(args.model))
    indices, poses = _sweep_frames(result, args.meshcat_frames)
    state = clm.evaluate(poses)
    unit = result.units[0]
    conds = np.array([result.data[unit]["cond_Jdh"][i] for i in indices])
    statuses = [str(result.data[unit]["status"][i]) for i in indices]
    points, cloud_conds, cloud_status = _cloud(result, unit)
    finite = cloud_conds[np.isfinite(cloud_conds) & (cloud_status == "ok")]
    scale = ColorScale(10 ** np.floor(np.log10(finite.min())), 10 ** np.ceil(np.log10(np.percentile(finite, 99)))) \
        if finite.size else ColorScale()
    legend = legend_html(scale, "cond(J_dh)", note=f"{len(poses)} animated poses (z = {poses[0, 2] * 1000:g} mm), "
                         f"{len(points)} visited poses as points above the platform; selection {result.selection}",
                         frame_values=[c if s == "ok" else np.nan for c, s in zip(conds, statuses)])
    _deliver(lambda window: draw_sweep(clm, window, state.configurations, conds, statuses, points, cloud_conds,
                                       cloud_status, scale), legend, args.html, "sweep")
