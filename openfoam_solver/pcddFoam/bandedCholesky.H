/*---------------------------------------------------------------------------*\
Class
    Foam::bandedCholesky

Description
    Direct solver for a symmetric lduMatrix: the LDL^T factorisation of its
    band, then one forward and one backward substitution. On the riser's
    structured grid (cells numbered row by row) the band is one row of cells
    wide, so the factorisation costs about nCells*nx^2 multiply-adds: on the
    study's 10 x 160 cells less than one sweep of an iterative solver's
    preconditioner times its iteration count, and the pressure is solved to
    round-off instead of to a tolerance. The pressure corrections of a time
    step share one matrix: its factors are kept and used again while every
    coefficient is the same to the bit.

    Serial only: a matrix with coupled interfaces (processor, cyclic
    patches) stops the run with the reason; use PCG there. The initial and
    final residuals are reported with OpenFOAM's normalisation, like those
    of the iterative solvers, so that logs and convergence checks read the
    same.

    Usage in system/fvSolution:
    \verbatim
    p
    {
        solver      bandedCholesky;
        tolerance   0;      // unused: a direct solve
        relTol      0;
        maxRefinements 3;   // iterative refinements at most (default 3)
    }
    \endverbatim

SourceFiles
    bandedCholesky.C

\*---------------------------------------------------------------------------*/

#ifndef bandedCholesky_H
#define bandedCholesky_H

#include "lduMatrix.H"

#include <vector>

namespace Foam
{

class bandedCholesky
:
    public lduMatrix::solver
{
public:

    TypeName("bandedCholesky");

    bandedCholesky
    (
        const word& fieldName,
        const lduMatrix& matrix,
        const FieldField<Field, scalar>& interfaceBouCoeffs,
        const FieldField<Field, scalar>& interfaceIntCoeffs,
        const lduInterfaceFieldPtrsList& interfaces,
        const dictionary& solverControls
    );

    //- Solve the matrix exactly (to round-off)
    virtual solverPerformance solve
    (
        scalarField& psi,
        const scalarField& source,
        const direction cmpt = 0
    ) const;

private:

    //- Iterative refinements after the solve, at most (they stop once one
    //  no longer halves the residual)
    const label maxRefinements_;

    //- A matrix (its coefficients, to recognise it) and its LDL^T factors
    struct factorisation
    {
        word field;
        const lduAddressing* addressing = nullptr;
        std::vector<scalar> diag, offDiag;
        label halfBandwidth = 0;
        std::vector<scalar> band;  // row i: L(i, i-b) .. L(i, i-1), D(i)
    };

    //- Factorise f's matrix (diag, offDiag on this matrix's addressing)
    void factorise(factorisation& f) const;

    //- The matrix's half bandwidth: the largest upper - lower of a face
    label halfBandwidth() const;

    //- |source - A psi| summed over the cells over OpenFOAM's
    //  normalisation of the residuals (from this psi, returned too)
    scalar normalisedResidual
    (
        const scalarField& psi,
        const scalarField& source,
        scalar& normalisation
    ) const;
};

} // End namespace Foam

#endif
