"""Messages in English and Russian.

The original program spoke Russian and had three messages ("please enter a
number from A to B", "please enter an integer from A to B", "please enter a
number"); oceanboat keeps their spirit. Every user-facing message has a key in
:data:`MESSAGES` with an English and a Russian text; :func:`translate` fills in
the fields. The language is chosen by ``--lang`` or, failing that, by the
locale (``LC_ALL``, ``LC_MESSAGES``, ``LANG``): a Russian locale selects Russian.
"""

from __future__ import annotations

import math
import os
from typing import Any

LANGUAGES = ("en", "ru")

MESSAGES: dict[str, dict[str, str]] = {
    "parameter_error": {
        "en": "{parameter} = {value}: {reason}",
        "ru": "{parameter} = {value}: {reason}",
    },
    "number_range": {
        "en": "please enter a number from {low} to {high}",
        "ru": "введите число от {low} до {high}",
    },
    "integer_range": {
        "en": "please enter an integer from {low} to {high}",
        "ru": "введите целое число от {low} до {high}",
    },
    "number": {
        "en": "please enter a number",
        "ru": "введите число",
    },
    "finite_number": {
        "en": "please enter a finite number (not NaN or infinity)",
        "ru": "введите конечное число (не NaN и не бесконечность)",
    },
    "integer": {
        "en": "please enter an integer",
        "ru": "введите целое число",
    },
    "boolean": {
        "en": "please enter true or false",
        "ru": "введите true или false",
    },
    "string": {
        "en": "please enter a text string",
        "ru": "введите строку",
    },
    "choice": {
        "en": "please enter one of: {choices}",
        "ru": "введите одно из значений: {choices}",
    },
    "vector": {
        "en": "please enter an array of {n} numbers, e.g. {example}",
        "ru": "введите массив из {n} чисел, например {example}",
    },
    "vector_nonzero": {
        "en": "please enter a non-zero vector of {n} numbers",
        "ru": "введите ненулевой вектор из {n} чисел",
    },
    "color": {
        "en": "please enter a colour [r, g, b] with each component from {low} to {high}",
        "ru": "введите цвет [r, g, b], каждая компонента от {low} до {high}",
    },
    "datetime": {
        "en": "please enter a date and time in ISO 8601 with a UTC offset, e.g. {example}",
        "ru": "введите дату и время в формате ISO 8601 со смещением от UTC, например {example}",
    },
    "datetime_naive": {
        "en": "the time has no UTC offset; add one, e.g. {example}",
        "ru": "у времени нет смещения от UTC; добавьте его, например {example}",
    },
    "table": {
        "en": "please enter a table of parameters ([{parameter}] in the scene file)",
        "ru": "введите таблицу параметров ([{parameter}] в файле сцены)",
    },
    "unknown_key": {
        "en": "unknown parameter{suggestion}; allowed here: {allowed}",
        "ru": "неизвестный параметр{suggestion}; допустимы: {allowed}",
    },
    "did_you_mean": {
        "en": " (did you mean {name}?)",
        "ru": " (может быть, {name}?)",
    },
    "must_be_less": {
        "en": "must be less than {other} = {other_value}",
        "ru": "должно быть меньше, чем {other} = {other_value}",
    },
    "must_not_exceed": {
        "en": "must not exceed {other} = {other_value}",
        "ru": "не должно превышать {other} = {other_value}",
    },
    "file_exists": {
        "en": "file not found",
        "ru": "файл не найден",
    },
    "file_extension": {
        "en": "please enter a file name ending in {choices}",
        "ru": "введите имя файла с расширением {choices}",
    },
    "dask_unreachable": {
        "en": "no Dask scheduler answered at {address} ({detail}); start one (dask scheduler) "
              "or use --dask local",
        "ru": "планировщик Dask по адресу {address} не ответил ({detail}); запустите его "
              "(dask scheduler) или укажите --dask local",
    },
    "workers_local_only": {
        "en": "--workers sets the size of a local cluster (--dask local); a real cluster "
              "has its own workers",
        "ru": "--workers задаёт размер локального кластера (--dask local); у настоящего "
              "кластера свои рабочие процессы",
    },
    "microfacet_needs_path": {
        "en": "microfacet boat materials need {other} = {other_value}: the Whitted "
              "integrator shades the original's Phong materials only",
        "ru": "микрограневые материалы лодки требуют {other} = {other_value}: интегратор "
              "Уиттеда освещает только фонговские материалы оригинала",
    },
    "energy_sum": {
        "en": "kd + ks + kr + kt = {total} exceeds 1: the material would reflect more light than it receives",
        "ru": "kd + ks + kr + kt = {total} больше 1: материал отражал бы больше света, чем получает",
    },
    "texture_unreadable": {
        "en": "the image file cannot be read as BMP, PNG, JPEG or EXR: {detail}",
        "ru": "файл изображения не читается как BMP, PNG, JPEG или EXR: {detail}",
    },
    "override_syntax": {
        "en": "please write key=value, e.g. {example}",
        "ru": "напишите ключ=значение, например {example}",
    },
    "scene_missing": {
        "en": "scene file {path} does not exist",
        "ru": "файл сцены {path} не существует",
    },
    "scene_unreadable": {
        "en": "scene file {path} cannot be read: {detail}",
        "ru": "файл сцены {path} не читается: {detail}",
    },
    "scene_not_text": {
        "en": "scene file {path} is not UTF-8 text (is it a binary file?)",
        "ru": "файл сцены {path} не является текстом UTF-8 (это двоичный файл?)",
    },
    "scene_syntax": {
        "en": "scene file {path} is not valid TOML: {detail}",
        "ru": "файл сцены {path} не является корректным TOML: {detail}",
    },
    "llvm_missing": {
        "en": ("no usable libLLVM (version 16 or newer) was found for Dr.Jit's CPU backend{detail}. "
               "Install one with `pip install karellen-llvm-core` (into this environment) or "
               "`apt-get install libllvm19`, or point DRJIT_LIBLLVM_PATH at a libLLVM.so of "
               "version 16 or newer."),
        "ru": ("не найдена подходящая libLLVM (версии 16 или новее) для CPU-бэкенда Dr.Jit{detail}. "
               "Установите её командой `pip install karellen-llvm-core` (в это окружение) или "
               "`apt-get install libllvm19`, либо укажите в DRJIT_LIBLLVM_PATH путь к libLLVM.so "
               "версии 16 или новее."),
    },
    "llvm_imported_first": {
        "en": ("Dr.Jit was imported before oceanboat and loaded LLVM {version}, which aborts "
               "inside the JIT. Import oceanboat before mitsuba/drjit, or set "
               "DRJIT_LIBLLVM_PATH to a libLLVM.so of version 16 or newer before starting Python."),
        "ru": ("Dr.Jit был импортирован раньше oceanboat и загрузил LLVM {version}, которая "
               "аварийно завершается в JIT. Импортируйте oceanboat раньше mitsuba/drjit или "
               "укажите DRJIT_LIBLLVM_PATH (libLLVM.so версии 16 или новее) до запуска Python."),
    },
    "llvm_env_bad": {
        "en": "DRJIT_LIBLLVM_PATH={path}: {detail}",
        "ru": "DRJIT_LIBLLVM_PATH={path}: {detail}",
    },
    "variant_missing": {
        "en": "Mitsuba variant {variant} is not available here: {detail}",
        "ru": "вариант Mitsuba {variant} здесь недоступен: {detail}",
    },
    "output_dir": {
        "en": "cannot write {path}: {detail}",
        "ru": "невозможно записать {path}: {detail}",
    },
    "error_prefix": {"en": "error", "ru": "ошибка"},
    "nonfinite": {
        "en": "warning: {count} pixels came out NaN or infinite and were set to black (a bug: "
              "please report it with the scene)",
        "ru": "предупреждение: {count} пикселов получились NaN или бесконечными и стали чёрными "
              "(это ошибка: сообщите о ней, приложив сцену)",
    },
    "saved": {"en": "saved {path}", "ru": "сохранено: {path}"},
    "scene_ok": {"en": "{path}: the scene is valid", "ru": "{path}: сцена корректна"},
    # oceanboat.wind (motion models, polar CSV files)
    "positive_number": {
        "en": "please enter a finite number greater than 0",
        "ru": "введите конечное число больше 0",
    },
    "polar_header": {
        "en": ("the polar's first line must be a header starting with one of {choices} "
               "followed by the true wind speeds; found {found}"),
        "ru": ("первая строка поляры должна быть заголовком, начинающимся с одного из "
               "{choices}, за которым следуют скорости истинного ветра; найдено: {found}"),
    },
    "polar_not_number": {
        "en": "line {line} of the polar: {text} is not a number",
        "ru": "строка {line} поляры: {text} не является числом",
    },
    "polar_axis": {
        "en": ("line {line} of the polar: the {axis} values must be finite, strictly "
               "increasing and within {low} to {high}"),
        "ru": ("строка {line} поляры: значения {axis} должны быть конечными, строго "
               "возрастающими и в пределах от {low} до {high}"),
    },
    "polar_row_length": {
        "en": "line {line} of the polar has {found} cells; the header has {expected}",
        "ru": "в строке {line} поляры {found} ячеек, а в заголовке {expected}",
    },
    "polar_speed": {
        "en": ("line {line} of the polar: boat speeds must be finite and not negative, "
               "found {found}"),
        "ru": ("строка {line} поляры: скорости лодки должны быть конечными и "
               "неотрицательными, найдено {found}"),
    },
    "polar_size": {
        "en": ("the polar needs at least {rows} true wind angles (rows) and {cols} true wind "
               "speeds (columns); it has {found_rows} and {found_cols}"),
        "ru": ("в поляре должно быть не меньше {rows} углов истинного ветра (строк) и {cols} "
               "скоростей истинного ветра (столбцов); найдено {found_rows} и {found_cols}"),
    },
    "polar_unreadable": {
        "en": "the polar file cannot be read as UTF-8 text: {detail}",
        "ru": "файл поляры не читается как текст UTF-8: {detail}",
    },
    "polar_type": {
        "en": "please enter the path of a polar CSV file",
        "ru": "введите путь к CSV-файлу поляры",
    },
    # oceanboat.animation (frame files)
    "frames_exist": {
        "en": ("{path} already holds {count} frame(s) of this animation; use --resume to "
               "finish the sequence, or choose another folder"),
        "ru": ("в папке {path} уже есть кадры этой анимации ({count}); добавьте --resume, "
               "чтобы досчитать последовательность, или выберите другую папку"),
    },
    "not_a_folder": {
        "en": "{path} exists and is not a folder",
        "ru": "{path} существует и не является папкой",
    },
    "video_frames_missing": {
        "en": ("the video needs all {total} frames in {path}; frame {index} is missing or "
               "damaged (finish the sequence with --resume)"),
        "ru": ("для видео нужны все {total} кадров в {path}; кадр {index} отсутствует или "
               "повреждён (досчитайте последовательность с --resume)"),
    },
    "gif_fps": {
        "en": ("please enter at most {high} frames per second for a GIF (its frame delays "
               "are in hundredths of a second, and viewers slow shorter delays down)"),
        "ru": ("для GIF введите не больше {high} кадров в секунду (задержки кадров в GIF "
               "задаются в сотых долях секунды, а слишком короткие задержки программы "
               "просмотра увеличивают)"),
    },
    "video_failed": {
        "en": "cannot write the video {path}: {detail}",
        "ru": "невозможно записать видео {path}: {detail}",
    },
    "animation_done": {
        "en": "{rendered} frame(s) rendered, {kept} already complete, in {path}",
        "ru": "построено кадров: {rendered}, уже готовых: {kept}, в папке {path}",
    },
}


def detect_language(explicit: str | None = None) -> str:
    """Return ``"en"`` or ``"ru"``: ``explicit`` if given, else from the locale."""
    if explicit:
        return explicit if explicit in LANGUAGES else "en"
    for variable in ("LC_ALL", "LC_MESSAGES", "LANG", "LANGUAGE"):
        value = os.environ.get(variable, "")
        if value:
            return "ru" if value.lower().startswith("ru") else "en"
    return "en"


def format_value(value: Any) -> str:
    """Show a value the way the user would write it in a TOML scene file."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        shown = value if len(value) <= 60 else value[:57] + "..."
        return '"' + shown.replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{...}"
    return str(value)


def translate(key: str, lang: str = "en", **fields: Any) -> str:
    """The message ``key`` in ``lang`` with ``fields`` filled in.

    Fields named ``value`` and ``other_value`` are shown as TOML values; nested
    reasons (see :class:`oceanboat.errors.ParameterError`) are translated too.
    """
    texts = MESSAGES[key]
    template = texts.get(lang) or texts["en"]
    shown = {}
    for name, field in fields.items():
        if hasattr(field, "render"):
            shown[name] = field.render(lang)
        elif name in ("value", "other_value"):
            shown[name] = format_value(field)
        else:
            shown[name] = field
    return template.format(**shown)
