"""The study's models as readable reference kernels (PAF, PCDD, drag laws, vdW, correlations) and the contact parameters.
May import liggfoam.base."""
