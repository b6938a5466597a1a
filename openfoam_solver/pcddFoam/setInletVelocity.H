// Interstitial inlet velocity = superficial u0 / eps of the inlet face. The
// superficial velocity may follow a ramp (inletRampStart, inletRampTime):
// 0 before the start, rising linearly to u0 over the ramp time, u0 after
// (a settled bed, then a fluidization curve); runTime is the end of the
// step being solved. A periodic riser has no inlet (meanFlowDrive).
if (!drive.active())
{
    const scalar sinceStart = runTime.value() - inletRampStart;
    const scalar share =
        inletRampTime > 0 ? max(scalar(0), min(scalar(1), sinceStart/inletRampTime))
      : (sinceStart >= -0.5*runTime.deltaTValue() ? scalar(1) : scalar(0));
    U.boundaryFieldRef()[inletPatchU] == share*inletSuperficial/eps.boundaryField()[inletPatchU];
}
