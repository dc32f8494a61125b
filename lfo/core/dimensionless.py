"""The paper's dimensionless LFO groups (its §III), from a Scene.

    f_tilde        = f_LFO a0 f0 / g                         (paper Fig. 7, collapse vs B)
    B              = a0 f0 F / sqrt(g L)                     (the Scene's own property)
    tau / tau_d,     tau_d = a0 f0 / (g F)                   (paper Fig. 9c)
    I_LFO / I_ref,   I_ref = (a0 f0)^5 d^2 / (g^3 F^2 L^2)    (paper eq. ILFOscaling; the Fig. 10
                                                             caption's single F is an erratum)
    V_T^2 N / (a0 f0)^2                                      (paper Fig. 10d; = 4 pi^2 phi(B) of
                                                             paper eq. V_T2)

L^2 is the cross-section Lx Ly. I_LFO is in the paper's convention (maximum of the two-sided
S(omega) per rad/s, m^2 s; see lfo.core.langevin), which is what makes I_LFO / I_ref and
V_T^2 N / (a0 f0)^2 consistent through paper eq. (ILFO).
"""

from __future__ import annotations


def scales(scene) -> dict[str, float]:
    """The reference scales: f_ref = g / (a0 f0) (Hz), tau_d (s), I_ref (m^2 s), V_ref^2 (m^2/s^2)."""
    a0f0 = scene.driving.amplitude * scene.driving.frequency
    g = scene.driving.gravity
    return {
        "f": 1.0 / scene.tau_osc,
        "tau": scene.tau_d,
        "i_lfo": a0f0**5 * scene.grains.diameter**2 / (g**3 * scene.layers**2 * scene.area),
        "v_t2": a0f0**2 / scene.n_particles,
    }


# (group, value key, error key, scale key) in the names of LFOResult
GROUPS = (("f_tilde", "f_lfo_hz", "f_lfo_err_hz", "f"),
          ("tau_over_tau_d", "tau_s", "tau_err_s", "tau"),
          ("i_lfo_tilde", "i_lfo", "i_lfo_err", "i_lfo"),
          ("v_t2_tilde", "v_t2", "v_t2_err", "v_t2"))


def groups(scene, values: dict[str, float | None]) -> dict[str, float | None]:
    """B and the groups f_tilde, tau_over_tau_d, i_lfo_tilde, v_t2_tilde with their *_err.

    ``values`` maps the LFOResult names (f_lfo_hz, f_lfo_err_hz, tau_s, tau_err_s, i_lfo,
    i_lfo_err, v_t2, v_t2_err) to numbers or None; each group is value / scale.
    """
    s = scales(scene)
    out: dict[str, float | None] = {"B": scene.B}
    for group, key, err_key, scale in GROUPS:
        for name, k in ((group, key), (group + "_err", err_key)):
            v = values.get(k)
            out[name] = None if v is None else v / s[scale]
    return out
