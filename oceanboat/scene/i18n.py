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
    "parameter_error_no_value": {
        "en": "{parameter}: {reason}",
        "ru": "{parameter}: {reason}",
    },
    "table": {
        "en": "please enter a table of parameters ([{group}] in the scene file), not a single value",
        "ru": "введите таблицу параметров ([{group}] в файле сцены), а не одно значение",
    },
    "number_above_range": {
        "en": "please enter a number greater than {low} and at most {high}",
        "ru": "введите число больше {low} и не больше {high}",
    },
    "fov_per_pixel": {
        "en": ("with {other} = {other_value}, the field of view may be at most {high} degrees "
               "(one pixel may span at most 1 radian)"),
        "ru": ("при {other} = {other_value} угол обзора может быть не больше {high} градусов "
               "(один пиксел может охватывать не больше 1 радиана)"),
    },
    "sun_angular_radius": {
        "en": ("the sun disc would have an angular radius of {angle} degrees; with {other} = "
               "{other_value} m please enter a radius from {low} to {high} m "
               "({angle_low} to {angle_high} degrees)"),
        "ru": ("угловой радиус солнечного диска был бы {angle} градусов; при {other} = "
               "{other_value} м введите радиус от {low} до {high} м "
               "(от {angle_low} до {angle_high} градусов)"),
    },
    "target_at_camera": {
        "en": "the point looked at is the camera's own position; please enter another point",
        "ru": "точка, на которую смотрит камера, совпадает с её положением; введите другую точку",
    },
    "datetime_range": {
        "en": "the date and time is outside the years 1 to 9999 in UTC; please enter another, e.g. {example}",
        "ru": "дата и время вне 1–9999 годов по UTC; введите другие, например {example}",
    },
    "animation_clock": {
        "en": ("the animation's clock ({frames} frames, {dt} s apart) would run past the year "
               "9999; please enter an earlier date or a shorter animation"),
        "ru": ("часы анимации ({frames} кадров через {dt} с) ушли бы за 9999 год; введите "
               "более раннюю дату или более короткую анимацию"),
    },
    "one_line": {
        "en": "please write it on one line, without newlines or other control characters",
        "ru": "напишите это в одну строку, без переводов строки и других управляющих символов",
    },
    "too_deep": {
        "en": "the value is nested too deeply (at most {depth} levels)",
        "ru": "значение вложено слишком глубоко (не больше {depth} уровней)",
    },
    "path_invalid": {
        "en": "this path cannot be used: {detail}",
        "ru": "этот путь нельзя использовать: {detail}",
    },
    "file_too_large": {
        "en": "the file has {size} bytes; at most {limit} bytes are read",
        "ru": "в файле {size} байт; читается не больше {limit} байт",
    },
    "texture_too_large": {
        "en": "the image has {width} x {height} pixels; a texture may have at most {limit} pixels",
        "ru": "в изображении {width} x {height} пикселов; в текстуре может быть не больше {limit} пикселов",
    },
    "output_is_folder": {
        "en": "is a folder; please enter a file name",
        "ru": "это папка; введите имя файла",
    },
    "output_unwritable": {
        "en": "cannot write there: {detail}",
        "ru": "туда невозможно записать: {detail}",
    },
    "aovs_exr_exists": {
        "en": "{path} exists and was not written by oceanboat; the AOV layers would replace it: "
              "choose another output name",
        "ru": "{path} существует и записан не oceanboat; слои AOV заменили бы его: "
              "выберите другое имя выходного файла",
    },
    "fixed_in_place": {
        "en": "cannot change in place; create a new Renderer",
        "ru": "нельзя изменить на месте; создайте новый Renderer",
    },
    "folder_locked": {
        "en": "{path} is in use by another oceanboat run (process {pid}); wait for it to finish "
              "or choose another folder",
        "ru": "папку {path} использует другой запуск oceanboat (процесс {pid}); дождитесь его "
              "завершения или выберите другую папку",
    },
    "resume_other_scene": {
        "en": ("{path}: frame {index} was not rendered from this scene (another scene, seed or "
               "program); only the same animation can be finished: choose another folder"),
        "ru": ("{path}: кадр {index} построен не по этой сцене (другая сцена, зерно или "
               "программа); досчитать можно только ту же анимацию: выберите другую папку"),
    },
    "scene_is_folder": {
        "en": "scene file {path} is a folder, not a file",
        "ru": "файл сцены {path} — это папка, а не файл",
    },
    "scene_not_regular": {
        "en": "scene file {path} is not a regular file",
        "ru": "файл сцены {path} не является обычным файлом",
    },
    "scene_too_large": {
        "en": "scene file {path} has {size} bytes; a scene file may have at most {limit} bytes",
        "ru": "в файле сцены {path} {size} байт; файл сцены может иметь не больше {limit} байт",
    },
    "scene_too_deep": {
        "en": "scene file {path} is nested too deeply",
        "ru": "файл сцены {path} вложен слишком глубоко",
    },
    "os_error": {
        "en": "cannot use {path}: {detail}",
        "ru": "невозможно использовать {path}: {detail}",
    },
    "memory_limit": {
        "en": ("a {width}×{height} render needs at least {needed} GB of memory, more than the "
               "limit of {limit} GB; raise render.memory_limit (0: half of the machine's memory) "
               "or render a smaller picture"),
        "ru": ("для изображения {width}×{height} нужно не меньше {needed} ГБ памяти, больше "
               "предела {limit} ГБ; увеличьте render.memory_limit (0: половина памяти машины) "
               "или постройте изображение поменьше"),
    },
    "output_exists": {
        "en": "the file exists; choose another name (it is never replaced)",
        "ru": "файл уже существует; выберите другое имя (он не заменяется)",
    },
    "export_render": {
        "en": "render it with stock Mitsuba: sh {script} [PYTHON]  (writes scene.exr beside it)",
        "ru": "построить его обычной Mitsuba: sh {script} [PYTHON]  (пишет scene.exr рядом)",
    },
    "out_of_memory": {
        "en": "not enough memory ({detail}); try a smaller picture (render.width, render.height)",
        "ru": "не хватает памяти ({detail}); попробуйте изображение поменьше (render.width, render.height)",
    },
    "interrupted": {
        "en": "interrupted; nothing half-written was left behind",
        "ru": "прервано; недописанных файлов не осталось",
    },
    "terminated": {
        "en": "terminated; nothing half-written was left behind",
        "ru": "остановлено; недописанных файлов не осталось",
    },
    "dask_task_failed": {
        "en": "a Dask worker failed: {detail}",
        "ru": "рабочий процесс Dask завершился с ошибкой: {detail}",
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
    "not_a_file": {
        "en": "this is a folder or a device, not a file",
        "ru": "это папка или устройство, а не файл",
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
    "mesh_unreadable": {
        "en": "the file cannot be read as a glTF/GLB, OBJ or PLY mesh: {detail}",
        "ru": "файл не читается как сетка glTF/GLB, OBJ или PLY: {detail}",
    },
    "mesh_empty": {
        "en": "the file holds no triangles (a mesh of a boat is needed)",
        "ru": "в файле нет треугольников (нужна сетка лодки)",
    },
    "mesh_too_many_faces": {
        "en": "the mesh has more than {limit} triangles",
        "ru": "в сетке больше {limit} треугольников",
    },
    "mesh_nonfinite": {
        "en": "the mesh has NaN or infinite vertex coordinates",
        "ru": "у вершин сетки есть координаты NaN или бесконечность",
    },
    "mesh_absurd_size": {
        "en": "the model's size {size} (along +Z, the bow, and overall) must be from {low} to {high} units",
        "ru": "размер модели {size} (вдоль +Z, к носу, и в целом) должен быть от {low} до {high} единиц",
    },
    "mesh_proportions": {
        "en": "the model's {what} is {ratio} × its length (+Z, the bow axis); a boat's is {low} to {high}",
        "ru": "{what} модели — {ratio} × её длины (+Z, ось к носу); у лодки от {low} до {high}",
    },
    "mesh_needed": {
        "en": "boat.model = \"mesh\" needs a mesh file here (glTF/GLB, OBJ or PLY)",
        "ru": "для boat.model = \"mesh\" здесь нужен файл сетки (glTF/GLB, OBJ или PLY)",
    },
    "fleet_index": {
        "en": "there is no fleet entry {index}: the fleet has {count} (the next is fleet[{count}])",
        "ru": "записи флота {index} нет: во флоте {count} (следующая — fleet[{count}])",
    },
    "fleet_entries": {
        "en": "please enter an array of at most {most} tables ([[fleet]] entries)",
        "ru": "введите массив не более чем из {most} таблиц (записей [[fleet]])",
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
    # oceanboat.boat.wind (motion models, polar CSV files)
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
    # oceanboat.jobs.animation (frame files)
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
    # oceanboat.jobs.vary and oceanboat.jobs.datasets (oceanboat dataset)
    "vary_missing": {
        "en": "missing: please give {field} ({choices})",
        "ru": "не задано: укажите {field} ({choices})",
    },
    "vary_relative": {
        "en": "a relative draw needs a number, vector, colour or date parameter, not a {kind} one",
        "ru": "относительная выборка возможна для числа, вектора, цвета или даты, а не для параметра типа {kind}",
    },
    "vary_absolute": {
        "en": "range [m] and bearing [deg] are drawn as they are: please leave out relative",
        "ru": "дальность [м] и пеленг [град] выбираются как есть: уберите relative",
    },
    "vary_conflict": {
        "en": "range and bearing place the boat: please draw them or {other}, not both",
        "ru": "дальность и пеленг задают место лодки: выбирайте их или {other}, но не всё вместе",
    },
    "vary_values": {
        "en": "please enter a non-empty array of the parameter's values",
        "ru": "введите непустой массив значений параметра",
    },
    "vary_weights": {
        "en": "please enter {n} non-negative weights with a positive sum",
        "ru": "введите {n} неотрицательных весов с положительной суммой",
    },
    "dataset_exists": {
        "en": ("{path} already holds {count} image(s) of a dataset; use --resume to finish it, "
               "or choose another folder"),
        "ru": ("в папке {path} уже есть изображения набора данных ({count}); добавьте --resume, "
               "чтобы досчитать его, или выберите другую папку"),
    },
    "dataset_incomplete": {
        "en": "{path}: image {index} is missing or damaged (finish the dataset with --resume)",
        "ru": "{path}: изображение {index} отсутствует или повреждено (досчитайте набор с --resume)",
    },
    "dataset_done": {
        "en": "{rendered} image(s) rendered, {kept} already complete, in {path}",
        "ru": "построено изображений: {rendered}, уже готовых: {kept}, в папке {path}",
    },
}


def detect_language(explicit: str | None = None) -> str:
    """Return ``"en"`` or ``"ru"``: ``explicit`` if given, else from the locale."""
    if explicit:
        return explicit if explicit in LANGUAGES else "en"
    # GNU gettext's order: LANGUAGE (a list such as "ru:en") first, then the locale.
    for variable in ("LANGUAGE", "LC_ALL", "LC_MESSAGES", "LANG"):
        value = os.environ.get(variable, "").split(":")[0].strip()
        if value:
            return "ru" if value.lower().startswith("ru") else "en"
    return "en"


#: Characters never printed raw in a message: C0/C1 controls and the bidirectional overrides.
_UNSAFE = {c for c in range(0x20)} | {0x7F} | set(range(0x80, 0xA0)) | set(range(0x202A, 0x202F)) \
    | set(range(0x2066, 0x206A))
_ESCAPES = {ord("\n"): "\\n", ord("\r"): "\\r", ord("\t"): "\\t"}


def escape_text(text: str) -> str:
    """``text`` with control characters shown as escapes (``\\n``, ``\\x1b``), safe for a terminal."""
    if not any(ord(c) in _UNSAFE for c in text):
        return text
    return "".join(_ESCAPES.get(ord(c), f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}")
                   if ord(c) in _UNSAFE else c for c in text)


def format_value(value: Any, depth: int = 0) -> str:
    """Show a value the way the user would write it in a TOML scene file (shortened)."""
    if depth > 4:
        return "..."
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
        return '"' + escape_text(shown.replace('"', '\\"')) + '"'
    if isinstance(value, (list, tuple)):
        items = [format_value(v, depth + 1) for v in value[:8]] + (["..."] if len(value) > 8 else [])
        return "[" + ", ".join(items) + "]"
    if isinstance(value, dict):
        return "{...}"
    return escape_text(str(value))


def translate(key: str, lang: str = "en", **fields: Any) -> str:
    """The message ``key`` in ``lang`` with ``fields`` filled in.

    Fields named ``value`` and ``other_value`` are shown as TOML values; nested
    reasons (see :class:`oceanboat.scene.errors.ParameterError`) are translated too.
    """
    texts = MESSAGES[key]
    template = texts.get(lang) or texts["en"]
    shown = {}
    for name, field in fields.items():
        if hasattr(field, "render"):
            shown[name] = field.render(lang)
        elif name in ("value", "other_value"):
            shown[name] = format_value(field)
        elif isinstance(field, str):
            shown[name] = escape_text(field)
        else:
            shown[name] = field
    return template.format(**shown)
