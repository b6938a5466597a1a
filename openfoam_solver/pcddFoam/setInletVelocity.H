// Interstitial inlet velocity = superficial u0 / eps of the inlet face.
U.boundaryFieldRef()[inletPatchU] == inletSuperficial/eps.boundaryField()[inletPatchU];
