"""The sea: the noise water and the spectral sea.

* the noise water (SPEC §6): its numpy noise (:mod:`oceanboat.sea.noise`), slope
  statistics and BSDF parameters (:mod:`oceanboat.sea.water`), the flat sea mesh
  (:mod:`oceanboat.sea.flat_mesh`);
* the spectral sea (SPEC §15): the wave spectrum (:mod:`oceanboat.sea.spectrum`) and its
  synthesis (:mod:`oceanboat.sea.waves`), mesh, surface, foam, wake, glint and waterline.
"""
