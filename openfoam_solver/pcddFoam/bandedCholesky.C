#include "bandedCholesky.H"
#include "addToRunTimeSelectionTable.H"

#include <algorithm>
#include <cmath>
#include <vector>

namespace Foam
{
    defineTypeNameAndDebug(bandedCholesky, 0);

    lduMatrix::solver::addsymMatrixConstructorToTable<bandedCholesky>
        addbandedCholeskySymMatrixConstructorToTable_;
}


Foam::bandedCholesky::bandedCholesky
(
    const word& fieldName,
    const lduMatrix& matrix,
    const FieldField<Field, scalar>& interfaceBouCoeffs,
    const FieldField<Field, scalar>& interfaceIntCoeffs,
    const lduInterfaceFieldPtrsList& interfaces,
    const dictionary& solverControls
)
:
    lduMatrix::solver
    (
        fieldName,
        matrix,
        interfaceBouCoeffs,
        interfaceIntCoeffs,
        interfaces,
        solverControls
    ),
    maxRefinements_(solverControls.getOrDefault<label>("maxRefinements", 3))
{
    forAll(interfaces_, patchi)
    {
        if (interfaces_.set(patchi))
        {
            FatalErrorInFunction
                << "solver bandedCholesky for " << fieldName_
                << ": the matrix has coupled interfaces (processor or cyclic"
                << " patches, e.g. a decomposed case); it solves one rank's"
                << " matrix only: use PCG there" << exit(FatalError);
        }
    }
}


Foam::label Foam::bandedCholesky::halfBandwidth() const
{
    const labelUList& lower = matrix_.lduAddr().lowerAddr();
    const labelUList& upper = matrix_.lduAddr().upperAddr();
    label width = 0;
    forAll(lower, facei)
    {
        width = max(width, upper[facei] - lower[facei]);
    }
    return width;
}


Foam::scalar Foam::bandedCholesky::normalisedResidual
(
    const scalarField& psi,
    const scalarField& source,
    scalar& normalisation
) const
{
    scalarField Apsi(psi.size());
    matrix_.Amul(Apsi, psi, interfaceBouCoeffs_, interfaces_, 0);
    scalarField work(psi.size());
    normalisation = normFactor(psi, source, Apsi, work);
    const scalarField residual(source - Apsi);
    return gSumMag(residual, matrix_.mesh().comm())/normalisation;
}


void Foam::bandedCholesky::factorise(factorisation& f) const
{
    const label n = f.diag.size();
    const label b = halfBandwidth();
    const label w = b + 1;
    f.halfBandwidth = b;

    // The lower band, row by row: L(i, j) for j = i-b .. i at i*w + j - i + b
    // (the diagonal last); A first, then overwritten by L and D in place.
    f.band.assign(size_t(n)*w, 0.0);
    const labelUList& lower = matrix_.lduAddr().lowerAddr();
    const labelUList& upper = matrix_.lduAddr().upperAddr();
    for (label i = 0; i < n; ++i)
    {
        f.band[size_t(i)*w + b] = f.diag[i];
    }
    forAll(lower, facei)
    {
        const label i = upper[facei], j = lower[facei];
        f.band[size_t(i)*w + j - i + b] = f.offDiag[facei];
    }
    auto row = [&](label i) { return f.band.data() + (size_t(i)*w + b - i); };

    // LDL^T, row by row: v[j] = L(i, j) D(j). Every row j that row i
    // reaches starts at or before row i's first column j0.
    std::vector<scalar> vStore(w, 0.0);
    for (label i = 0; i < n; ++i)
    {
        const label j0 = max(label(0), i - b);
        scalar* const Li = row(i);
        scalar* const v = vStore.data() - j0;
        for (label j = j0; j < i; ++j)
        {
            const scalar* const Lj = row(j);
            scalar s = Li[j];
            for (label k = j0; k < j; ++k)
            {
                s -= v[k]*Lj[k];
            }
            v[j] = s;
            Li[j] = s/Lj[j];
        }
        scalar d = Li[i];
        for (label k = j0; k < i; ++k)
        {
            d -= v[k]*Li[k];
        }
        if (!(std::isfinite(d) && d != 0))
        {
            f.field.clear();  // not a factorisation to use again
            FatalErrorInFunction
                << "solver bandedCholesky for " << fieldName_
                << ": the matrix is singular at cell " << i
                << " (pivot " << d << "): no fixed value and no reference"
                << " level for the field?" << exit(FatalError);
        }
        Li[i] = d;
    }
}


Foam::solverPerformance Foam::bandedCholesky::solve
(
    scalarField& psi,
    const scalarField& source,
    const direction cmpt
) const
{
    scalar normalisation = 1;
    const scalar initialResidual = normalisedResidual(psi, source, normalisation);

    const label n = psi.size();
    const scalarField& diag = matrix_.diag();
    const scalarField& offDiag = matrix_.upper();

    // The pressure corrections of one time step share their matrix (the
    // same rAU): the factors of the last one are kept and used again while
    // every coefficient is the same to the bit.
    static factorisation last;
    const bool same =
        last.field == fieldName_ && last.addressing == &matrix_.lduAddr()
     && last.diag.size() == size_t(n) && last.offDiag.size() == size_t(offDiag.size())
     && std::equal(last.diag.begin(), last.diag.end(), diag.cdata())
     && std::equal(last.offDiag.begin(), last.offDiag.end(), offDiag.cdata());
    if (!same)
    {
        last.field = fieldName_;
        last.addressing = &matrix_.lduAddr();
        last.diag.assign(diag.cdata(), diag.cdata() + n);
        last.offDiag.assign(offDiag.cdata(), offDiag.cdata() + offDiag.size());
        factorise(last);
    }
    const label b = last.halfBandwidth, w = b + 1;
    const scalar* const band = last.band.data();
    // row(i)[j] = L(i, j), j = i-b .. i
    auto row = [&](label i) { return band + (size_t(i)*w + b - i); };

    // One solve with the factors: L z = r, then D y = z, then L^T x = y.
    auto substitute = [&](scalarField& x)
    {
        for (label i = 0; i < n; ++i)
        {
            const scalar* const Li = row(i);
            scalar s = x[i];
            for (label k = max(label(0), i - b); k < i; ++k)
            {
                s -= Li[k]*x[k];
            }
            x[i] = s;
        }
        for (label i = 0; i < n; ++i)
        {
            x[i] /= row(i)[i];
        }
        for (label i = n - 1; i >= 0; --i)
        {
            // Column i of L below the diagonal, scattered once x[i] is final.
            const scalar* const Li = row(i);
            const scalar xi = x[i];
            for (label k = max(label(0), i - b); k < i; ++k)
            {
                x[k] -= Li[k]*xi;
            }
        }
    };

    psi = source;
    substitute(psi);

    // Iterative refinement: the dense cells' drag makes the matrix stiff
    // (coefficients over many decades), and the factors' round-off then
    // leaves a residual well above the matrix's own; each refinement costs
    // one product and one substitution, and stops when it gains no more.
    // The last product's residual is the solution's final one.
    scalarField Apsi(n), correction(n);
    scalar residual = GREAT;
    for (label refinement = 0; ; ++refinement)
    {
        matrix_.Amul(Apsi, psi, interfaceBouCoeffs_, interfaces_, cmpt);
        correction = source - Apsi;
        const scalar next = gSumMag(correction, matrix_.mesh().comm());
        const bool gains = next < 0.5*residual;
        residual = next;
        if (!gains || refinement == maxRefinements_) break;
        substitute(correction);
        psi += correction;
    }

    const scalar finalResidual = residual/normalisation;
    return solverPerformance
    (
        typeName, fieldName_, initialResidual, finalResidual, 1, true, false
    );
}
