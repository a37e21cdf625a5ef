"""`brdfx scene FILE...` (BRDF Explorer's Lit Object view, headless) and `brdfx compare
REF TEST` (the same scene from the same samples, judged by FLIP against its noise
floor)."""
from __future__ import annotations

import numpy as np

from ..brdf import params as P
from ..brdf.file import load_file
from ..errors import BrdfxError
from ..scene.flip import flip, ldr, stats
from .common import (EXPOSURE, GAMMA, Progress, add_force, add_json, add_param, angle,
                     number, param_assignments, write_json)

SIZE = number(16, 2048, integer=True)
SCENE_SAMPLES = number(1, 65536, integer=True)


def add_scene_options(p) -> None:
    from .. import scene
    p.add_argument("--object", default="sphere", metavar="sphere|teapot|torus|PATH",
                   help="what is lit: sphere (default), teapot (Newell's, built in), "
                   "torus, or a mesh file (.obj, .ply, "
                   ".stl ... through trimesh; scaled to fit [-1, 1] as BRDF Explorer's "
                   "unitize does)")
    p.add_argument("--light", choices=scene.LIGHTS, default="ibl",
                   help="ibl: the environment, sampled as BRDF Explorer samples it "
                   "(default); directional: one light in eye space")
    p.add_argument("--env", default="furnace", metavar="furnace|spot|sky|PATH",
                   help="the environment of --light ibl, fixed to the camera: furnace "
                   "(1 everywhere, the default), spot, sky, a lat-long .hdr/.exr "
                   "image (OpenImageIO) or a BRDF Explorer .penv probe")
    p.add_argument("--sampling", choices=scene.SAMPLINGS, default="uniform",
                   help="uniform over the cube's faces (BRDF Explorer's 'No IS', the "
                   "default) or importance-sampled by the environment's luminance "
                   "('IBL IS', with float32 tables)")
    p.add_argument("--samples", type=SCENE_SAMPLES, default=scene.TOTAL_SAMPLES,
                   help=f"samples per pixel, in {SCENE_SAMPLES.range} (default "
                   f"{scene.TOTAL_SAMPLES}, BRDF Explorer's)")
    p.add_argument("--size", type=SIZE, default=512,
                   help=f"pixels per side, in {SIZE.range} (default 512)")
    p.add_argument("--theta-in", type=angle, default=45.0, metavar="DEG",
                   help=f"--light directional: its theta in eye space, in {angle.range} "
                   "(default 45)")
    p.add_argument("--phi-in", type=angle, default=45.0, metavar="DEG",
                   help=f"--light directional: its phi, in {angle.range} (default 45)")
    p.add_argument("--exposure", type=EXPOSURE, default=0.0,
                   help=f"display: stops, in {EXPOSURE.range} (default 0)")
    p.add_argument("--gamma", type=GAMMA, default=2.2,
                   help=f"display gamma, in {GAMMA.range} (default 2.2)")
    add_param(p)
    p.add_argument("-o", "--output", metavar="OUT.png|OUT.exr", default=None,
                   help="the picture (default: ./scene.png or ./compare.png); scene "
                   "also writes the linear image as OUT.exr (the files side by side)")
    add_force(p, "overwrite OUT even if brdfx did not write it")


def add_commands(sub) -> None:
    p = sub.add_parser("scene", help="BRDF Explorer's Lit Object view: the files' lobes "
                       "lighting an object under an environment (Mesa)",
                       description="Render each file's BRDF on an object as BRDF "
                       "Explorer's Lit Object view does: orthographic camera, view "
                       "vector (0, 0, 1) in eye space, the environment fixed to the "
                       "camera, BRDF Explorer's sample sequence; display = colour x "
                       "2^exposure, ^(1/gamma).")
    p.add_argument("files", nargs="+", metavar="FILE", help="analytic .brdf file(s)")
    add_scene_options(p)
    add_json(p, "the linear mean and centre pixel of each image")
    p.set_defaults(func=run_scene)

    c = sub.add_parser("compare", help="two files in the same scene from the same "
                       "samples: FLIP against its noise floor, and their energy",
                       description="Render REF and TEST in one scene from the same "
                       "sample directions (the difference is the lobes', not Monte "
                       "Carlo noise) and judge it with NVIDIA's FLIP (LDR-FLIP on the "
                       "displayed images, HDR-FLIP on the linear ones), beside the "
                       "noise floor: REF against REF rendered with another scramble.")
    c.add_argument("files", nargs=2, metavar="FILE", help="REF and TEST (.brdf)")
    add_scene_options(c)
    add_json(c, "FLIP statistics, noise floor and energies")
    c.set_defaults(func=run_compare)


def _scene(args, scramble: int = 0):
    from .. import scene
    return scene.Scene(object=args.object, light=args.light, env=args.env,
                       samples=args.samples, size=args.size, theta_in=args.theta_in,
                       phi_in=args.phi_in, exposure=args.exposure, gamma=args.gamma,
                       scramble=scramble, sampling=args.sampling)


def _load(args):
    from ..scene import env, objects
    objects.identity(args.object)         # a missing or unknown object: before any work
    if args.light == "ibl":
        env.Environment(args.env)         # a damaged image or probe too
    files = [load_file(f) for f in args.files]
    settings = P.settings_for(files, param_assignments(args.param))
    return files, settings


def _check_output(args, default: str, exr: bool = False):
    from .. import outputs
    from ..views import plots
    out = args.output or default
    if exr and out.lower().endswith(".exr"):
        outputs.resolve(out, args.force)
    elif not out.lower().endswith(".png"):
        raise BrdfxError("the picture is written as PNG" + (" or EXR" if exr else "")
                         + ": name it OUT.png" + (" or OUT.exr" if exr else ""), out)
    else:
        plots.check_output(out, args.force)
    if args.json:
        from .. import outputs
        outputs.resolve(args.json, args.force)
    return out


def run_scene(args) -> int:
    from .. import scene
    out = _check_output(args, "scene.png", exr=True)
    files, settings = _load(args)
    progress = Progress()
    sc = _scene(args)
    images, rows = [], []
    progress.stage(f"rendering {len(files)} file{'s' * (len(files) > 1)}: {sc.describe()}")
    for bf, s, img in zip(files, settings, scene.render_many(files, sc, settings, progress)):
        images.append(img)
        inside = img.linear[img.mask]
        rows.append({"file": bf.path, "params": s, "linear_mean": inside.mean(0).tolist(),
                     "centre_linear": img.centre().tolist(),
                     "centre_display": img.display()[sc.size // 2, sc.size // 2].tolist(),
                     "nonfinite_samples": img.nonfinite})
    if out.lower().endswith(".exr"):
        from .. import outputs
        from ..scene import env
        linear = np.concatenate([img.shown_linear() for img in images], axis=1)
        outputs.write(out, env.exr_bytes(linear), args.force, suffix=".exr")
    else:
        _figure([(bf.path, img) for bf, img in zip(files, images)], sc, out, args.force)
    report = {"scene": sc.describe(), "images": rows, "picture": out}
    if args.json:
        write_json(report, args.json, args.force)
    else:
        for r in rows:
            c = r["centre_display"]
            print(f"{r['file']}: centre {c} of 255 (linear {r['centre_linear'][0]:.4f}), "
                  f"mean {np.mean(r['linear_mean']):.4f}"
                  + (f"; {r['nonfinite_samples']} samples not finite"
                     if r["nonfinite_samples"] else ""))
        print(f"picture: {out} ({sc.describe()})")
    return 0


def run_compare(args) -> int:
    from .. import scene
    out = _check_output(args, "compare.png")
    files, settings = _load(args)
    progress = Progress()
    sc = _scene(args)
    progress.stage(f"rendering {len(files)} files and the noise floor: {sc.describe()}")
    ref, test = scene.render_many(files, sc, settings, progress)   # the same samples
    floor = scene.render(files[0], _scene(args, scramble=1), settings[0], progress)
    progress.stage("FLIP")
    maps = {"ldr": flip(ldr(ref), ldr(test), False),
            "hdr": flip(ref.shown_linear(), test.shown_linear(), True)}
    noise = flip(ldr(ref), ldr(floor), False)
    mask = ref.mask | test.mask
    energy = [scene.albedo(bf, s) for bf, s in zip(files, settings)]
    report = {"scene": sc.describe(), "ref": files[0].path, "test": files[1].path,
              "flip": stats(maps["ldr"], mask), "hdr_flip": stats(maps["hdr"], mask),
              "noise_floor": stats(noise, mask),
              "energy": {"ref": float(np.mean(energy[0])), "test": float(np.mean(energy[1])),
                         "ratio": float(np.mean(energy[1]) / np.mean(energy[0]))
                         if np.mean(energy[0]) > 0 else None},
              "picture": out}
    _compare_figure(ref, test, maps["ldr"], files, sc, report, out, args.force)
    if args.json:
        write_json(report, args.json, args.force)
    else:
        f, n, e = report["flip"], report["noise_floor"], report["energy"]
        print(f"{sc.describe()}\nFLIP (LDR) {files[1].path} against {files[0].path}: mean "
              f"{f['mean']:.4f}, p95 {f['p95']:.4f}, p99 {f['p99']:.4f}, max {f['max']:.4f}"
              f"\nnoise floor (REF against another scramble): mean {n['mean']:.4f}, "
              f"p99 {n['p99']:.4f}\nfurnace albedo: REF {e['ref']:.4f}, TEST {e['test']:.4f}"
              + (f" ({e['ratio']:.2f}x)" if e["ratio"] is not None else "")
              + f"\npicture: {out}")
    return 0


def _figure(items, sc, out, force) -> None:
    import os
    import matplotlib.pyplot as plt
    from ..views import plots
    fig, axes = plt.subplots(1, len(items), figsize=(4 * len(items), 4.4), squeeze=False)
    for ax, (path, img) in zip(axes[0], items):
        ax.imshow(img.display(), interpolation="nearest")
        ax.set_title(os.path.basename(path), fontsize=10)
        ax.axis("off")
    # one line under one picture is too long for its width: wrapped there
    title = f"Lit Object: {sc.describe()}"
    fig.suptitle(title.replace(", ", ",\n", 1) if len(items) == 1 else title, fontsize=10)
    plots.save(fig, out, force)


def _compare_figure(ref, test, flip_map, files, sc, report, out, force) -> None:
    import os
    import matplotlib.pyplot as plt
    from ..views import plots
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.6))
    names = [os.path.basename(b.path) for b in files]
    axes[0].imshow(ref.display())
    axes[0].set_title(f"REF {names[0]}", fontsize=9)
    axes[1].imshow(test.display())
    axes[1].set_title(f"TEST {names[1]}", fontsize=9)
    im = axes[2].imshow(flip_map, cmap="magma", vmin=0, vmax=1)
    fig.colorbar(im, ax=axes[2], fraction=0.046)
    f = report["flip"]
    axes[2].set_title(f"FLIP: mean {f['mean']:.3f}, p99 {f['p99']:.3f} (noise floor "
                      f"{report['noise_floor']['mean']:.3f})", fontsize=9)
    diff = np.abs(test.shown_linear() - ref.shown_linear()).mean(-1)
    im = axes[3].imshow(diff, cmap="viridis")
    fig.colorbar(im, ax=axes[3], fraction=0.046)
    e = report["energy"]
    axes[3].set_title(f"|TEST - REF| (linear); furnace albedo {e['ref']:.3f} vs "
                      f"{e['test']:.3f}", fontsize=9)
    for ax in axes:
        ax.axis("off")
    fig.suptitle(f"Lit Object: {sc.describe()}", fontsize=10)
    plots.save(fig, out, force)



# ------------------------------------------------------------------ the demo's scene
DEMO_SCENE = dict(object="teapot", env="sky", size=256)
DEMO_N = (25.0, 100.0, 256.0)
DEMO_MAX_FLIP = 0.02


def demo_outputs(out_dir) -> list[str]:
    import os
    return [os.path.join(out_dir, "scene", "lit_object.png"),
            os.path.join(out_dir, "scene", "lit_object.json")]


def demo_step(out_dir, args, plan) -> list[str]:
    """pow, the paper's combined lobe and the lobe the scene chooses (select --scene
    over n 25 .. 256 on the first GPU compiler target, else opcount) on the teapot
    under the sky at n = 25, 100, 256, with FLIP maps against pow."""
    import os
    from .. import outputs, scene
    from ..bench import choose, scene_judge, targets as targets_mod
    from ..brdf import export
    png, js = demo_outputs(out_dir)
    plan.check(png, js)
    brdfs = os.path.join(out_dir, "brdfs")
    pw, gg = (load_file(os.path.join(brdfs, f)) for f in ("blinn_phong.brdf",
                                                           "paper_combined.brdf"))
    counted = [t for t in targets_mod.parse(None).names if t != "llvmpipe"]
    target = counted[0] if counted else "opcount"
    spec = scene_judge.SceneSpec(DEMO_SCENE["object"], DEMO_SCENE["env"])
    sel = choose.select(DEMO_N[0], DEMO_N[-1], targets=targets_mod.parse([target]),
                        scene=(spec, DEMO_MAX_FLIP, "p99", 64, scene.TOTAL_SAMPLES),
                        progress=None)
    chosen = export.build(choose.export_spec(sel.winner.variant, DEMO_N[0], DEMO_N[-1])) \
        if sel.winner else None
    sc = scene.Scene(**DEMO_SCENE)
    rows, report = [], {"scene": sc.describe(), "selection": {
        "winner": sel.winner.variant.id if sel.winner else None, "target": target,
        "max_flip": DEMO_MAX_FLIP, "flip_stat": "p99", "n_range": [DEMO_N[0], DEMO_N[-1]],
        "judged_at": "64 x 64"}, "rows": []}
    files = [("blinn_phong.brdf (pow)", pw), ("paper_combined.brdf", gg)]
    if chosen is not None:
        files.append((f"{sel.winner.label} (chosen)", chosen))
    for n in DEMO_N:
        imgs = scene.render_many([bf for _, bf in files], sc,
                                 [{"n": n} if any(p.name == "n" for p in bf.parameters)
                                  else None for _, bf in files])
        maps = [flip(ldr(imgs[0]), ldr(i), False) for i in imgs[1:]]
        figures = [stats(m, imgs[0].mask) for m in maps]
        rows.append((n, imgs, maps, figures))
        report["rows"].append({"n": n, "flip": {name: st for (name, _), st in
                                                zip(files[1:], figures)}})
    _demo_figure(rows, files, sc, png, plan)
    plan.write(js, outputs.to_json(report))
    lines = [f"Lit Object view ({sc.describe()}): {png}"]
    for n, _, _, figures in rows:
        lines.append(f"  n = {n:g}: FLIP p99 against pow: " + ", ".join(
            f"{name.split(' ')[0]} {st['p99']:.3f}" for (name, _), st in zip(files[1:],
                                                                             figures)))
    if sel.winner is None:
        lines.append(f"  no candidate within FLIP p99 {DEMO_MAX_FLIP:g}: {sel.failure()}")
    return lines


def _demo_figure(rows, files, sc, out, plan) -> None:
    import matplotlib.pyplot as plt
    from ..views import plots
    cols = len(files) + len(files) - 1
    fig, axes = plt.subplots(len(rows), cols, figsize=(3.1 * cols, 3.3 * len(rows)),
                             squeeze=False)
    for r, (n, imgs, maps, figures) in enumerate(rows):
        for c, ((name, _), img) in enumerate(zip(files, imgs)):
            axes[r, c].imshow(img.display())
            axes[r, c].set_title(f"{name}, n = {n:g}", fontsize=8)
        for k, (m, st) in enumerate(zip(maps, figures)):
            ax = axes[r, len(files) + k]
            ax.imshow(m, cmap="magma", vmin=0, vmax=1)
            ax.set_title(f"FLIP {files[k + 1][0].split(' ')[0]} vs pow\nmean "
                         f"{st['mean']:.3f}, p99 {st['p99']:.3f}", fontsize=8)
    for ax in axes.reshape(-1):
        ax.axis("off")
    fig.suptitle(f"BRDF Explorer's Lit Object view, headless: {sc.describe()} (FLIP: "
                 "magma, 0 .. 1)", fontsize=10)
    fig.tight_layout()
    plan.check(out)
    plots.save(fig, out, plan.force)
