"""The sky: the sun, the atmosphere, twilight, and the environment map they are baked into.

* :mod:`oceanboat.sky.sun` — the sun's position and its clear-sky light;
* :mod:`oceanboat.sky.atmosphere` — haze and fog (Koschmieder);
* :mod:`oceanboat.sky.twilight` — the sky with the sun below the horizon;
* :mod:`oceanboat.sky.envmap` — the sky and the deep water as a lat-long map;
* :mod:`oceanboat.sky.bake` — Mitsuba's ``sunsky`` at the map's directions.

``oceanboat.sky`` was the environment map's module before it was this package,
and still hands out its names (``oceanboat.sky.DEEP_WATER_BELOW_SPECTRAL``).
"""

from oceanboat._aliases import forward

__getattr__ = forward(__name__, "oceanboat.sky.envmap")
