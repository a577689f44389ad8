"""The base class of oceanboat's BSDFs: what they answer alike (the attribute interface of
:mod:`.attributes`, ``eval`` and ``pdf`` from ``eval_pdf``).

Imported by the BSDF plugins once a Mitsuba variant is set (``mi.BSDF`` needs one);
:mod:`.attributes` itself stays importable without Mitsuba.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

from .attributes import ATTRIBUTES


class AttributeBSDF(mi.BSDF):
    """What every oceanboat BSDF answers alike (their base class).

    ``has_attribute`` for the names of :mod:`.attributes`, ``eval_attribute`` as
    ``eval_attribute_3``, and ``eval`` and ``pdf`` from the BSDF's own
    ``eval_pdf``; ``oceanboat_attributes`` tells the Whitted integrator to ask.
    """

    oceanboat_attributes = True

    def eval(self, ctx, si, wo, active=True):
        return self.eval_pdf(ctx, si, wo, active)[0]

    def pdf(self, ctx, si, wo, active=True):
        return self.eval_pdf(ctx, si, wo, active)[1]

    def has_attribute(self, name, active=True):
        return mi.Bool(name in ATTRIBUTES)

    def eval_attribute(self, name, si, active=True):
        return self.eval_attribute_3(name, si, active)

    def surface_attribute_3(self, name, si, active, color, normal):
        """``eval_attribute_3`` of a surface: ``color()`` for ``color``, ``normal()`` turned to
        the side of ``si.n`` for ``normal``, any scalar attribute as a grey triple."""
        if name == "color":
            return mi.Color3f(color())
        if name == "normal":
            n = normal()
            return mi.Color3f(dr.select(dr.dot(n, si.n) < 0, -n, n))
        value = self.eval_attribute_1(name, si, active)
        return mi.Color3f(value, value, value)
