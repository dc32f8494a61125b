"""The one analysis pipeline (PSD, LFO peak, low-pass, autocorrelation, decorrelation time,
intensity, Langevin fit), signal reading and its plots. It knows no route."""
