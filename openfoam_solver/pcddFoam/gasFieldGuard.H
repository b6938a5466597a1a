/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Function
    Foam::firstNotFinite, Foam::courantAbove

Description
    Numerical guards: the cell of a Courant number above the case's limit;
    the first cell where a field is not finite, as
    "gas velocity U in cell 17 at (x y z) is (nan 0 0)", or an empty string;
    and the check of a list of those over all ranks that stops the run with
    the time step named (telling the DEM side first). Checked on the
    particles' momentum source before the gas solve and on U and p after it,
    so that a bad step stops where it starts instead of sending NaN on.

\*---------------------------------------------------------------------------*/

#ifndef gasFieldGuard_H
#define gasFieldGuard_H

#include "fvCFD.H"

#include <cmath>
#include <sstream>
#include <string>

namespace Foam
{

namespace guardDetail
{
    inline bool finite(scalar v) { return std::isfinite(v); }
    inline bool finite(const vector& v)
    {
        return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
    }
    inline void write(std::ostream& out, scalar v) { out << v; }
    inline void write(std::ostream& out, const vector& v)
    {
        out << '(' << v.x() << ' ' << v.y() << ' ' << v.z() << ')';
    }
}

template<class Type>
std::string firstNotFinite
(
    const GeometricField<Type, fvPatchField, volMesh>& field,
    const std::string& description
)
{
    forAll(field, celli)
    {
        if (guardDetail::finite(field[celli])) continue;
        const vector& c = field.mesh().C()[celli];
        std::ostringstream out;
        out << description << " in cell " << celli << " at (" << c.x() << ' ' << c.y() << ' ' << c.z()
            << ") is ";
        guardDetail::write(out, field[celli]);
        return out.str();
    }
    return "";
}

//- The cell of the largest gas Courant number if it is above the limit, as
//  "gas Courant number 1.3 in cell 17 at (x y z), above maxCourant 1"
inline std::string courantAbove(const surfaceScalarField& phi, scalar deltaT, scalar limit)
{
    const fvMesh& mesh = phi.mesh();
    const scalarField sumPhi(fvc::surfaceSum(mag(phi))().primitiveField());
    label worst = -1;
    scalar largest = 0;
    forAll(sumPhi, celli)
    {
        const scalar co = 0.5*sumPhi[celli]/mesh.V()[celli]*deltaT;
        if (co > largest)
        {
            largest = co;
            worst = celli;
        }
    }
    if (worst < 0 || largest <= limit) return "";
    const vector& c = mesh.C()[worst];
    std::ostringstream out;
    out << "gas Courant number " << largest << " in cell " << worst << " at (" << c.x() << ' ' << c.y()
        << ' ' << c.z() << "), above maxCourant " << limit;
    return out.str();
}

}

#endif
