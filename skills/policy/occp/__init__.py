"""The learned pick-and-place policies of the thesis' chapter 3: MOSAIC and its object-conditioned
variants (MOSAIC-CTOD, MOSAIC-COD = OCCP), one configuration (`config.py`) and one modelling
module (`model.py`) for all of them, the variant chosen by name."""
