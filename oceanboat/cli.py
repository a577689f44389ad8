"""The ``oceanboat`` command: a thin layer over the library.

Each subcommand parses its arguments, builds the scene and calls library
functions. Imports are lazy, so ``--help`` and ``oceanboat sun`` answer
without loading Mitsuba. Bad input gives a message in the user's language
(``--lang en|ru``, or the locale) naming the parameter, the value and what is
allowed, and exit status 2 — never a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from oceanboat.scene.i18n import detect_language

#: Exit status for bad input (as argparse uses).
EXIT_USAGE = 2

HELP = {
    "prog": {"en": "Realistic images and animations of the sea with a sailing boat, on Mitsuba 3.",
             "ru": "Реалистичные изображения и анимации моря с парусной лодкой на Mitsuba 3."},
    "lang": {"en": "language of messages: en or ru (default: from the locale)",
             "ru": "язык сообщений: en или ru (по умолчанию — по локали)"},
    "scene": {"en": "scene file (TOML); the built-in default scene when absent",
              "ru": "файл сцены (TOML); без него — встроенная сцена по умолчанию"},
    "set": {"en": "override a parameter, e.g. --set wind.speed=12 (repeatable; TOML values)",
            "ru": "изменить параметр, например --set wind.speed=12 (можно несколько раз; значения TOML)"},
    "render": {"en": "render a picture (PNG or EXR)", "ru": "построить изображение (PNG или EXR)"},
    "render_out": {"en": "output file, .png or .exr (default: oceanboat.png)",
                   "ru": "выходной файл, .png или .exr (по умолчанию oceanboat.png)"},
    "aovs": {"en": "also write depth, normal and boat-mask layers (EXR; next to a PNG)",
             "ru": "записать также слои глубины, нормали и маски лодки (EXR; рядом с PNG)"},
    "validate": {"en": "check a scene file (exit 0 if valid, 2 if not)",
                 "ru": "проверить файл сцены (код 0 — верна, 2 — нет)"},
    "sun": {"en": "the sun's position for a place and time", "ru": "положение солнца для места и времени"},
    "datetime": {"en": "date and time, ISO 8601 with UTC offset", "ru": "дата и время, ISO 8601 со смещением от UTC"},
    "lat": {"en": "latitude, degrees north", "ru": "широта, градусы (север +)"},
    "lon": {"en": "longitude, degrees east", "ru": "долгота, градусы (восток +)"},
    "model": {"en": "position model", "ru": "модель положения"},
    "json": {"en": "print one JSON object", "ru": "вывести один объект JSON"},
    "boat": {"en": "export the boat mesh (.ply, .obj, .glb) in its own frame: +x bow, +y up, "
                   "+z starboard, the waterline at y = 0",
             "ru": "экспортировать сетку лодки (.ply, .obj, .glb) в её системе координат: +x нос, "
                   "+y вверх, +z правый борт, ватерлиния при y = 0"},
    "boat_out": {"en": "output mesh file", "ru": "файл сетки"},
    "params": {"en": "list every scene parameter with unit, range and default",
               "ru": "перечислить параметры сцены с единицами, диапазонами и значениями по умолчанию"},
    "save": {"en": "write the scene (with overrides) as TOML", "ru": "записать сцену (с изменениями) в TOML"},
    "animate": {"en": "render an animation: frames and a video", "ru": "построить анимацию: кадры и видео"},
    "frames": {"en": "number of frames", "ru": "число кадров"},
    "dt": {"en": "time between frames, seconds", "ru": "время между кадрами, секунды"},
    "fps": {"en": "frames per second of the video", "ru": "кадров в секунду в видео"},
    "anim_out": {"en": "output folder for the frames", "ru": "папка для кадров"},
    "video": {"en": "video file (.mp4 or .gif)", "ru": "видеофайл (.mp4 или .gif)"},
    "resume": {"en": "keep complete frames and render only the missing ones",
               "ru": "оставить готовые кадры и построить только недостающие"},
    "compare": {"en": "compare the Whitted image with a path-traced reference",
                "ru": "сравнить изображение Уиттеда с эталоном трассировки путей"},
    "export": {"en": "export the scene as Mitsuba XML for stock Mitsuba",
               "ru": "экспортировать сцену в XML Mitsuba"},
    "new": {"en": "write a starter scene file: every parameter with its default, unit and range as comments",
            "ru": ("записать заготовку сцены: каждый параметр со значением по умолчанию, "
                   "единицами и диапазоном в комментариях")},
    "new_file": {"en": "the scene file to write (.toml; an existing file is never replaced)",
                 "ru": "файл сцены (.toml; существующий файл не заменяется)"},
    "scenes": {"en": "list the shipped scenes (render one by name: oceanboat render sunset)",
               "ru": "перечислить поставляемые сцены (построить по имени: oceanboat render sunset)"},
    "bench": {"en": "benchmark render time against pixel count", "ru": "замерить время построения от числа пикселей"},
    "quick": {"en": "a short run (under 2 minutes)", "ru": "короткий прогон (меньше 2 минут)"},
    "outdir": {"en": "output folder", "ru": "выходная папка"},
    "dask": {"en": "render on Dask: 'local' (the default with no ADDRESS) starts worker processes "
                   "here; an address such as tcp://host:8786 uses that scheduler",
             "ru": "строить на Dask: 'local' (по умолчанию без АДРЕСА) запускает рабочие процессы "
                   "здесь; адрес вида tcp://host:8786 — этот планировщик"},
    "workers": {"en": "worker processes of the local Dask cluster (default: one per two cores)",
                "ru": "рабочих процессов локального кластера Dask (по умолчанию: по одному на два ядра)"},
    "spp": {"en": "samples per pixel", "ru": "выборок на пиксел"},
    "ref_spp": {"en": "samples per pixel of the reference", "ru": "выборок на пиксел для эталона"},
    "dataset": {"en": "render a dataset of randomised images with COCO annotations, masks, depth and horizon",
                "ru": "построить набор случайных изображений с разметкой COCO, масками, глубиной и горизонтом"},
    "n_images": {"en": "number of images", "ru": "число изображений"},
    "ds_seed": {"en": "dataset seed: image i is a function of (seed, i) only (default 0)",
                "ru": "зерно набора: изображение i зависит только от (зерна, i) (по умолчанию 0)"},
    "vary": {"en": "vary.toml: distributions of scene parameters (default: docs/dataset.md)",
             "ru": "vary.toml: распределения параметров сцены (по умолчанию: docs/dataset.md)"},
    "ds_resume": {"en": "keep complete images and render only the missing ones",
                  "ru": "оставить готовые изображения и построить только недостающие"},
    "no_exr": {"en": "do not write the EXR (radiance and depth) of each image",
               "ru": "не записывать EXR (яркость и глубина) для каждого изображения"},
}


#: argparse's own messages in Russian. argparse looks each up through its
#: module's gettext function ``_`` when it builds a parser or prints usage and
#: errors; :func:`_argparse_language` answers from this table meanwhile.
ARGPARSE_RU = {
    "usage: ": "использование: ",
    "positional arguments": "позиционные аргументы",
    "options": "параметры",
    "show this help message and exit": "показать эту справку и выйти",
    "show program's version number and exit": "показать версию программы и выйти",
    "%(prog)s: error: %(message)s\n": "%(prog)s: ошибка: %(message)s\n",
    "argument %(argument_name)s: %(message)s": "аргумент %(argument_name)s: %(message)s",
    "the following arguments are required: %s": "не хватает обязательных аргументов: %s",
    "unrecognized arguments: %s": "неизвестные аргументы: %s",
    "invalid choice: %(value)r (choose from %(choices)s)":
        "недопустимое значение: %(value)r (возможны: %(choices)s)",
    "invalid %(type)s value: %(value)r": "недопустимое значение типа %(type)s: %(value)r",
    "expected one argument": "ожидается одно значение",
    "expected at most one argument": "ожидается не больше одного значения",
    "expected at least one argument": "ожидается хотя бы одно значение",
    "ambiguous option: %(option)s could match %(matches)s":
        "неоднозначный параметр: %(option)s подходит к %(matches)s",
    "not allowed with argument %s": "нельзя вместе с аргументом %s",
    "one of the arguments %s is required": "нужен один из аргументов %s",
    "ignored explicit argument %r": "лишнее значение %r",
}


@contextlib.contextmanager
def _argparse_language(lang: str):
    """Within the block, argparse speaks ``lang`` (its own words, from :data:`ARGPARSE_RU`)."""
    if lang != "ru":
        yield
        return
    original = argparse._
    argparse._ = lambda text: ARGPARSE_RU.get(text) or original(text)
    try:
        yield
    finally:
        argparse._ = original


def _h(key: str, lang: str) -> str:
    return HELP[key][lang]


def _dask_arguments(parser: argparse.ArgumentParser, lang: str) -> None:
    parser.add_argument("--dask", nargs="?", const="local", metavar="ADDRESS", help=_h("dask", lang))
    parser.add_argument("--workers", metavar="N", help=_h("workers", lang))


def _scene_arguments(parser: argparse.ArgumentParser, lang: str) -> None:
    parser.add_argument("scene", nargs="?", help=_h("scene", lang))
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help=_h("set", lang))


def build_parser(lang: str) -> argparse.ArgumentParser:
    """The argument parser, with help in ``lang``."""
    parser = argparse.ArgumentParser(prog="oceanboat", description=_h("prog", lang))
    parser.add_argument("--lang", choices=("en", "ru"), help=_h("lang", lang))
    from oceanboat import __version__

    parser.add_argument("--version", action="version", version=f"oceanboat {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("render", help=_h("render", lang), description=_h("render", lang))
    _scene_arguments(p, lang)
    p.add_argument("-o", "--output", default="oceanboat.png", help=_h("render_out", lang))
    p.add_argument("--aovs", action="store_true", help=_h("aovs", lang))
    _dask_arguments(p, lang)

    p = sub.add_parser("validate", help=_h("validate", lang), description=_h("validate", lang))
    _scene_arguments(p, lang)
    p.add_argument("--save", metavar="FILE.toml", help=_h("save", lang))

    p = sub.add_parser("new", help=_h("new", lang), description=_h("new", lang))
    p.add_argument("file", metavar="FILE.toml", help=_h("new_file", lang))

    p = sub.add_parser("sun", help=_h("sun", lang), description=_h("sun", lang))
    p.add_argument("--datetime", required=True, help=_h("datetime", lang))
    p.add_argument("--lat", type=float, required=True, help=_h("lat", lang))
    p.add_argument("--lon", type=float, required=True, help=_h("lon", lang))
    p.add_argument("--model", choices=("precise", "simple"), default="precise",
                   help=_h("model", lang))
    p.add_argument("--json", action="store_true", help=_h("json", lang))

    p = sub.add_parser("boat", help=_h("boat", lang), description=_h("boat", lang))
    _scene_arguments(p, lang)
    p.add_argument("-o", "--output", required=True, help=_h("boat_out", lang))

    p = sub.add_parser("params", help=_h("params", lang), description=_h("params", lang))
    p.add_argument("--json", action="store_true", help=_h("json", lang))

    p = sub.add_parser("animate", help=_h("animate", lang), description=_h("animate", lang))
    _scene_arguments(p, lang)
    p.add_argument("--frames", help=_h("frames", lang))
    p.add_argument("--dt", help=_h("dt", lang))
    p.add_argument("--fps", help=_h("fps", lang))
    p.add_argument("-o", "--output", required=True, help=_h("anim_out", lang))
    p.add_argument("--video", help=_h("video", lang))
    p.add_argument("--resume", action="store_true", help=_h("resume", lang))
    _dask_arguments(p, lang)

    p = sub.add_parser("compare", help=_h("compare", lang), description=_h("compare", lang))
    _scene_arguments(p, lang)
    p.add_argument("-o", "--output", required=True, help=_h("outdir", lang))
    p.add_argument("--spp", help=_h("spp", lang))
    p.add_argument("--ref-spp", dest="ref_spp", help=_h("ref_spp", lang))

    p = sub.add_parser("export", help=_h("export", lang), description=_h("export", lang))
    _scene_arguments(p, lang)
    p.add_argument("-o", "--output", required=True, help=_h("outdir", lang))

    p = sub.add_parser("dataset", help=_h("dataset", lang), description=_h("dataset", lang))
    _scene_arguments(p, lang)
    p.add_argument("-n", required=True, metavar="N", help=_h("n_images", lang))
    p.add_argument("-o", "--output", required=True, help=_h("outdir", lang))
    p.add_argument("--seed", metavar="S", help=_h("ds_seed", lang))
    p.add_argument("--vary", metavar="VARY.toml", help=_h("vary", lang))
    p.add_argument("--resume", action="store_true", help=_h("ds_resume", lang))
    p.add_argument("--no-exr", dest="no_exr", action="store_true", help=_h("no_exr", lang))
    _dask_arguments(p, lang)

    sub.add_parser("scenes", help=_h("scenes", lang), description=_h("scenes", lang))

    p = sub.add_parser("bench", help=_h("bench", lang), description=_h("bench", lang))
    p.add_argument("-o", "--output", required=True, help=_h("outdir", lang))
    p.add_argument("--quick", action="store_true", help=_h("quick", lang))
    return parser


def _scene(args: argparse.Namespace, extra: dict | None = None):
    from oceanboat.scene.model import apply_overrides, default_scene, load_scene, parse_override

    overrides = dict(parse_override(text) for text in args.overrides)
    overrides.update(extra or {})
    if args.scene:
        return load_scene(_shipped_or_file(args.scene), overrides)
    return apply_overrides(default_scene(), overrides) if overrides else default_scene()


def _shipped_or_file(name: str) -> str:
    """``name`` as a file, or a shipped scene's name (``oceanboat render sunset``) when no such file exists."""
    try:
        if Path(name).exists() or Path(name).suffix or "/" in name:
            return name
    except (OSError, ValueError):  # a name too long for the system: the scene loader says so
        return name
    from oceanboat import scenes

    shipped = scenes.scene_path(name)
    return str(shipped) if shipped.is_file() else name


def _cmd_scenes(args: argparse.Namespace, lang: str) -> None:
    from oceanboat import scenes

    for name in scenes.names():
        print(name)


def _say(lang: str, key: str, **fields) -> None:
    from oceanboat.scene.i18n import translate

    print(translate(key, lang, **fields))


def _cmd_render(args: argparse.Namespace, lang: str) -> None:
    from oceanboat.jobs import cluster
    from oceanboat.rendering.outputs import check_image_path
    from oceanboat.rendering.renderer import render
    from oceanboat.scene.params import parse_count

    output = check_image_path(args.output)
    if args.aovs and output.suffix.lower() == ".png":
        _check_aovs_exr(output.with_suffix(".exr"))
    scene = _scene(args, {"render.aovs": True} if args.aovs else None)
    workers = parse_count(args.workers, "--workers", 1, cluster.MAX_LOCAL_WORKERS)
    if args.dask is None:
        if workers is not None:
            from oceanboat.scene.errors import ParameterError

            raise ParameterError("--workers", workers, "workers_local_only")
        result = render(scene, progress=None)  # a bar over the bands, on a terminal
    else:
        client = cluster.open_client(args.dask, workers)
        try:
            result = cluster.render_bands(client, scene)
        finally:
            cluster.close_client(client)
    if result.nonfinite_pixels:
        from oceanboat.scene.i18n import translate

        print(translate("nonfinite", lang, count=result.nonfinite_pixels), file=sys.stderr)
    result.save(output)
    _say(lang, "saved", path=str(output.resolve()))
    if args.aovs and output.suffix.lower() == ".png":
        exr = output.with_suffix(".exr")
        result.save(exr)
        _say(lang, "saved", path=str(exr.resolve()))


def _check_aovs_exr(exr: Path) -> None:
    """The EXR written next to a PNG by ``--aovs`` may replace only an earlier oceanboat EXR."""
    from oceanboat.rendering.outputs import check_output_path
    from oceanboat.scene.errors import ParameterError

    check_output_path(exr, "--aovs")
    if exr.exists():
        try:
            from oceanboat.rendering.outputs import read_exr_header

            ours = "oceanboat_scene" in read_exr_header(exr)
        except Exception:  # not an EXR at all
            ours = False
        if not ours:
            raise ParameterError("--aovs", True, "aovs_exr_exists", path=str(exr))


def _cmd_validate(args: argparse.Namespace, lang: str) -> None:
    if args.save:
        from oceanboat.rendering.outputs import check_output_path

        check_output_path(args.save, "--save")
    scene = _scene(args)
    if args.save:
        from oceanboat.scene.model import save_scene

        save_scene(scene, args.save)
        _say(lang, "saved", path=args.save)
    _say(lang, "scene_ok", path=args.scene or "default")


def _cmd_new(args: argparse.Namespace, lang: str) -> None:
    """``oceanboat new FILE.toml``: a commented starter scene; an existing file is kept."""
    from oceanboat.rendering.outputs import atomic_write_bytes, check_output_path
    from oceanboat.scene.errors import ParameterError
    from oceanboat.scene.starter import starter_text

    path = check_output_path(args.file, "FILE.toml")
    if path.suffix.lower() != ".toml":
        raise ParameterError("FILE.toml", str(path), "file_extension", choices=".toml")
    if path.exists():
        raise ParameterError("FILE.toml", str(path), "output_exists")
    atomic_write_bytes(path, starter_text().encode("utf-8"))
    _say(lang, "saved", path=str(path))


def _cmd_sun(args: argparse.Namespace, lang: str) -> None:
    from oceanboat.scene.params import Param, check_value
    from oceanboat.sky.sun import sun_position

    when = check_value("--datetime", args.datetime, Param("datetime", ""))
    check_value("--lat", args.lat, Param("float", "", low=-90.0, high=90.0))
    check_value("--lon", args.lon, Param("float", "", low=-180.0, high=180.0))
    position = sun_position(when, args.lat, args.lon, model=args.model)
    report = position.to_dict()
    if args.json:
        print(json.dumps(report))
    else:
        for key, value in report.items():
            print(f"{key}: {value}")


def _cmd_boat(args: argparse.Namespace, lang: str) -> None:
    from oceanboat.boat.meshes import export_boat
    from oceanboat.boat.scene_boat import boat_export_meshes
    from oceanboat.rendering.outputs import check_output_path

    check_output_path(args.output)
    scene = _scene(args)
    # The boat's own frame (+x bow, +y up, +z starboard), floating at its draft.
    export_boat(boat_export_meshes(scene), args.output)
    _say(lang, "saved", path=args.output)


def _cmd_params(args: argparse.Namespace, lang: str) -> None:
    from oceanboat.scene.model import describe_parameters

    rows = describe_parameters()
    if args.json:
        print(json.dumps(rows, default=str, indent=1))
        return
    for row in rows:
        unit = f" [{row['unit']}]" if row["unit"] else ""
        print(f"{row['name']}{unit} = {row['default']!s}  ({allowed_text(row)})  {row['doc']}")


def _number(x) -> str:
    """A range end as typed in a scene file: 2147483647, 1e+06, 0.05 (never 2.14748e+09)."""
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x)) if abs(x) < 1e6 else f"{x:g}"
    return f"{x:g}"


def allowed_text(row: dict) -> str:
    """What ``oceanboat params`` shows as a parameter's allowed values."""
    if row["choices"]:
        return ", ".join(row["choices"])
    if row["kind"] == "bool":
        return "true or false"
    if row["kind"] == "datetime":
        return "ISO 8601 with a UTC offset"
    if row["kind"] == "path":
        return "a file path" + (", optional" if row["optional"] else "")
    if row["low"] is None:
        return ""
    show = (lambda x: str(int(x))) if row["kind"] == "int" else _number
    return f"{show(row['low'])} to {show(row['high'])}" + (", optional" if row["optional"] else "")


def _cmd_animate(args: argparse.Namespace, lang: str) -> None:
    """``oceanboat animate``: ``--frames/--dt/--fps`` as TOML values (the scene names animation.<name>)."""
    from oceanboat.jobs.animation import animate
    from oceanboat.jobs.cluster import MAX_LOCAL_WORKERS
    from oceanboat.rendering.outputs import check_output_path
    from oceanboat.scene.model import parse_override
    from oceanboat.scene.params import parse_count

    check_output_path(args.output, folder=True)
    if args.video:
        check_output_path(args.video, "--video")
    extra = dict(parse_override(f"animation.{name}={getattr(args, name)}")
                 for name in ("frames", "dt", "fps") if getattr(args, name, None) is not None)
    scene = _scene(args, extra)
    workers = parse_count(args.workers, "--workers", 1, MAX_LOCAL_WORKERS)
    if workers is not None and args.dask not in (None, "local"):
        from oceanboat.scene.errors import ParameterError

        raise ParameterError("--workers", workers, "workers_local_only")
    result = animate(scene, args.output, video=args.video, resume=args.resume, progress=True,
                     dask=args.dask, workers=workers)
    _say(lang, "animation_done", rendered=len(result.rendered), kept=len(result.kept),
         path=str(result.out_dir))
    if result.video is not None:
        _say(lang, "saved", path=str(result.video))


def _cmd_compare(args: argparse.Namespace, lang: str) -> None:
    """``oceanboat compare``: ``--spp`` / ``--ref-spp`` parsed here, the comparison in the library."""
    from oceanboat.jobs.comparison import REF_SPP_RANGE, SPP_RANGE, compare
    from oceanboat.rendering.outputs import check_output_path
    from oceanboat.scene.params import parse_count

    check_output_path(args.output, folder=True)
    spp = parse_count(args.spp, "--spp", *SPP_RANGE)
    ref_spp = parse_count(args.ref_spp, "--ref-spp", *REF_SPP_RANGE)
    compare(_scene(args), args.output, spp=spp, ref_spp=ref_spp, progress=sys.stderr.isatty())
    _say(lang, "saved", path=str(Path(args.output) / "report.md"))


def _cmd_export(args: argparse.Namespace, lang: str) -> None:
    from oceanboat.jobs.export import export_scene
    from oceanboat.rendering.outputs import check_output_path

    check_output_path(args.output, folder=True)
    path = export_scene(_scene(args), args.output, progress=None)  # a bar, on a terminal
    _say(lang, "saved", path=str(path))
    _say(lang, "export_render", script=str(path.parent / "render.sh"))


def _cmd_dataset(args: argparse.Namespace, lang: str) -> None:
    """``oceanboat dataset``: parse ``-n``, ``--seed``, ``--vary``, ``--workers``; build the scene; run."""
    from oceanboat.jobs.cluster import MAX_LOCAL_WORKERS
    from oceanboat.jobs.datasets import MAX_IMAGES, dataset
    from oceanboat.rendering.outputs import check_output_path
    from oceanboat.scene.errors import ParameterError
    from oceanboat.scene.params import parse_count

    check_output_path(args.output, folder=True)
    n = parse_count(args.n, "-n", 1, MAX_IMAGES)
    seed = parse_count(args.seed, "--seed", 0, 2**31 - 1) if args.seed is not None else 0
    workers = parse_count(args.workers, "--workers", 1, MAX_LOCAL_WORKERS)
    if workers is not None and args.dask != "local":
        raise ParameterError("--workers", workers, "workers_local_only")
    scene = _scene(args)
    vary = None
    if args.vary is not None:
        from oceanboat.jobs.vary import load_vary

        vary = load_vary(args.vary, scene)
    result = dataset(scene, n, args.output, seed=seed, vary=vary, resume=args.resume, exr=not args.no_exr,
                     dask=args.dask, workers=workers, progress=True)
    _say(lang, "dataset_done", rendered=len(result.rendered), kept=len(result.kept), path=str(result.out_dir))


def _cmd_bench(args: argparse.Namespace, lang: str) -> None:
    from oceanboat.jobs.bench import run_bench
    from oceanboat.rendering.outputs import check_output_path

    check_output_path(args.output, folder=True)

    result = run_bench(args.output, quick=args.quick)
    for name in ("fit_plain", "fit_textured"):
        fit = result[name]
        print(f"{name}: {fit['slope_s_per_megapixel']:.3f} s/MP + {fit['intercept_s']:.3f} s, "
              f"R² = {fit['r2']:.4f}")
    print(f"texture overhead: {100 * result['texture_overhead']:+.1f} %")
    _say(lang, "saved", path=str(Path(args.output) / "bench.png"))


COMMANDS = {"render": _cmd_render, "validate": _cmd_validate, "sun": _cmd_sun,
            "boat": _cmd_boat, "params": _cmd_params, "animate": _cmd_animate,
            "compare": _cmd_compare, "export": _cmd_export, "bench": _cmd_bench,
            "dataset": _cmd_dataset, "scenes": _cmd_scenes, "new": _cmd_new}


def _language_from_argv(argv: list[str]) -> str | None:
    for i, arg in enumerate(argv):
        if arg == "--lang" and i + 1 < len(argv):
            return argv[i + 1]
        if arg.startswith("--lang="):
            return arg.split("=", 1)[1]
    return None


#: Exit statuses after SIGINT (Ctrl-C) and SIGTERM, as shells report them (128 + signal).
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143


def _error(lang: str, text: str) -> int:
    from oceanboat.scene.i18n import translate

    print(f"oceanboat: {translate('error_prefix', lang)}: {text}", file=sys.stderr)
    return EXIT_USAGE


def main(argv: list[str] | None = None) -> int:
    """Run the ``oceanboat`` command; returns the exit status.

    0: done; 2: bad input or an output that cannot be written (one message,
    no traceback); 130 after Ctrl-C, 143 after SIGTERM (temporary files
    removed, child processes ended).
    """
    from oceanboat.scene.errors import OceanboatError
    from oceanboat.scene.i18n import translate

    argv = list(sys.argv[1:] if argv is None else argv)
    lang = detect_language(_language_from_argv(argv))
    with _argparse_language(lang):
        args = build_parser(lang).parse_args(argv)
    import signal

    from oceanboat.jobs.cleanup import exit_cleanly_on_signals

    messages = {signal.SIGINT: f"oceanboat: {translate('interrupted', lang)}",
                signal.SIGTERM: f"oceanboat: {translate('terminated', lang)}"}
    try:
        with exit_cleanly_on_signals(messages):
            COMMANDS[args.command](args, lang)
    except OceanboatError as error:
        return _error(lang, error.message(lang))
    except KeyboardInterrupt:  # raised by code that saw the signal before our watcher
        print(messages[signal.SIGINT], file=sys.stderr)
        return EXIT_INTERRUPTED
    except RecursionError:
        return _error(lang, translate("too_deep", lang, depth="?"))
    except MemoryError as error:
        return _error(lang, translate("out_of_memory", lang, detail=str(error) or "MemoryError"))
    except OSError as error:  # the last net: a file the checks could not foresee (a full disk)
        path = error.filename if error.filename is not None else "?"
        return _error(lang, translate("os_error", lang, path=str(path),
                                      detail=error.strerror or str(error)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
