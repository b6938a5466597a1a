/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    The command line: the notes and options of pcddFoam (included in main before
    the root case is set).

\*---------------------------------------------------------------------------*/

argList::addNote
(
    "Volume-averaged gas solver of a pseudo-2D CFD-DEM riser"
    " (liggfoam: PAF voidage, PCDD drag)."
);

argList::addBoolOption
(
    "particleGasOnly",
    "write <startTime>/particleGas (the gas at the particles from the fields"
    " of the start time) and the cell fields gradP, Fp and eps it comes"
    " from, and stop, without solving"
);

argList::addOption
(
    "couple",
    "address",
    "run coupled with the DEM side connecting to unix:PATH or tcp:HOST:PORT"
);
argList::addOption
(
    "couplingSchedule",
    "lockstep|overlapped",
    "lockstep (default): the DEM side waits for the gas of each step;"
    " overlapped: it runs with the gas of the previous step while this"
    " side solves (coupling/PROTOCOL.md)"
);
argList::addOption
(
    "couplingTimeout",
    "seconds",
    "longest wait for the DEM side (default 120)"
);
