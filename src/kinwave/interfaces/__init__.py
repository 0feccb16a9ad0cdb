"""The model of interacting kinetic waves, Figs. 3-4: model, event kernel, fixed-step march, early-time theory, bench."""
