/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::demLink

Description
    The CFD end of the coupling (coupling/PROTOCOL.md): accepts the DEM
    side's connection, checks the handshake, receives the particles of each
    exchange into the couplingCloud and sends back the gas at the particles
    and the cell porosity field. On several ranks the master holds the
    socket and passes every particle to all ranks (each then owns its cells
    of the grid). Any protocol error is reported to the DEM side (ERROR
    frame) and stops the solver with a FatalError naming the peer and the
    step.

\*---------------------------------------------------------------------------*/

#ifndef demLink_H
#define demLink_H

#include "fvCFD.H"
#include "couplingCloud.H"

#include "liggfoam/protocol.h"

#include <memory>

namespace Foam
{

class demLink
{
    std::unique_ptr<liggfoam::protocol::Channel> channel_;
    int64_t step_ = 0;
    std::vector<int64_t> ids_;
    double exchangeSeconds_ = 0;
    double interpolateSeconds_ = 0;

    [[noreturn]] void fail(const std::string& message)
    {
        if (channel_) channel_->send_error(step_, "pcddFoam: " + message);
        channel_.reset();
        FatalErrorInFunction
            << "coupling, exchange " << step_ << ": " << message.c_str() << exit(FatalError);
        std::abort();
    }

public:

    demLink
    (
        const std::string& address,
        scalar timeout,
        const couplingCloud& cloud,
        const Time& runTime,
        scalar demDeltaT,
        label capacity
    )
    {
        namespace p = liggfoam::protocol;
        p::Hello mine;
        mine.side = "cfd";
        mine.dem_dt = demDeltaT;
        mine.cfd_dt = runTime.deltaTValue();
        mine.interval = std::llround(mine.cfd_dt/demDeltaT);
        const liggfoam::UniformGrid& g = cloud.grid();
        const double domain[6] = {g.x0, g.x1, g.y0, g.y1, 0.0, cloud.thickness()};
        std::copy(domain, domain + 6, mine.domain);
        mine.grid[0] = g.nx;
        mine.grid[1] = g.ny;
        mine.capacity = capacity;
        mine.sends = p::kCfdSends;
        Info<< "demLink: waiting for the DEM side at " << address.c_str()
            << " (timeout " << timeout << " s)" << endl;
        if (!Pstream::master()) return;
        try
        {
            channel_.reset(new p::Channel(p::Channel::accept(address, "DEM side", timeout)));
            channel_->send(mine.frame());
            const p::Hello theirs = p::Hello::from(channel_->receive("the DEM side's HELLO"));
            const std::string problem = p::mismatch(mine, theirs);
            if (!problem.empty()) fail("handshake refused: " + problem);
        }
        catch (const p::ProtocolError& e)
        {
            fail(e.what());
        }
        Info<< "demLink: connected, " << mine.interval << " DEM steps per exchange"
            << nl << endl;
    }

    //- Receive the next exchange into the cloud; false when the DEM side ended
    bool receive(couplingCloud& cloud, const Time& runTime)
    {
        namespace p = liggfoam::protocol;
        const auto t0 = std::chrono::steady_clock::now();
        // The master reads the frame; every rank gets the particles.
        label more = 1;
        List<scalar> px, py, radius, force;
        if (Pstream::master())
        {
            try
            {
                const p::Frame f = channel_->receive("DEM_TO_CFD of step " + std::to_string(step_ + 1));
                if (f.kind == p::Kind::end)
                {
                    more = 0;
                }
                else
                {
                    p::expect(f, p::Kind::dem_to_cfd, step_ + 1, "DEM side");
                    if (mag(f.time - runTime.value()) > 1e-6*runTime.deltaTValue())
                    {
                        throw p::ProtocolError
                        (
                            "the DEM side is at t = " + p::num(f.time) + " s, the gas at t = "
                          + p::num(runTime.value()) + " s"
                        );
                    }
                    if (runTime.value() + 0.5*runTime.deltaTValue() > runTime.endTime().value())
                    {
                        throw p::ProtocolError("an exchange past the gas end time " + p::num(runTime.endTime().value()));
                    }
                    const uint64_t n = f.count;
                    ids_ = f.require("id", p::Type::i64, 1, n).i64;
                    const auto& x = f.require("x", p::Type::f64, 3, n).f64;
                    f.require("v", p::Type::f64, 3, n);
                    const auto& r = f.require("radius", p::Type::f64, 1, n).f64;
                    const auto& fo = f.require("force", p::Type::f64, 3, n).f64;
                    px.setSize(n); py.setSize(n); radius.setSize(n); force.setSize(3*n);
                    for (uint64_t k = 0; k < n; ++k)
                    {
                        px[k] = x[3*k];
                        py[k] = x[3*k + 1];
                        radius[k] = r[k];
                    }
                    forAll(force, k) force[k] = fo[k];
                }
            }
            catch (const p::ProtocolError& e)
            {
                ++step_;
                fail(e.what());
            }
        }
        Pstream::scatter(more);
        if (!more) return false;
        ++step_;
        Pstream::scatter(px);
        Pstream::scatter(py);
        Pstream::scatter(radius);
        Pstream::scatter(force);
        cloud.setParticles
        (
            std::vector<double>(px.begin(), px.end()),
            std::vector<double>(py.begin(), py.end()),
            std::vector<double>(radius.begin(), radius.end()),
            std::vector<double>(force.begin(), force.end())
        );
        exchangeSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return true;
    }

    //- Send the gas at the particles and the porosity field
    void send
    (
        const couplingCloud& cloud,
        const volVectorField& U,
        const volVectorField& gradP,
        const volScalarField& eps
    )
    {
        namespace p = liggfoam::protocol;
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<double> u, g, e, field;
        cloud.interpolate(U, gradP, eps, u, g, e, &field);  // collective
        interpolateSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!Pstream::master()) return;
        p::Frame f;
        f.kind = p::Kind::cfd_to_dem;
        f.step = step_;
        f.time = U.time().value() - U.time().deltaTValue();
        f.count = int64_t(ids_.size());
        f.fields =
        {
            p::Field::ints("id", ids_),
            p::Field::reals("u", u, 3),
            p::Field::reals("gradp", g, 3),
            p::Field::reals("eps_cell", e),
            p::Field::reals("eps_field", std::move(field))
        };
        try
        {
            channel_->send(f);
        }
        catch (const p::ProtocolError& err)
        {
            fail(err.what());
        }
        exchangeSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    //- Answer the DEM side's END
    void finish()
    {
        namespace p = liggfoam::protocol;
        if (!Pstream::master()) return;
        try
        {
            p::Frame end;
            end.kind = p::Kind::end;
            end.step = step_;
            channel_->send(end);
        }
        catch (const p::ProtocolError& e)
        {
            Warning << "demLink: could not answer END: " << e.what() << endl;
        }
        Info<< "demLink: " << step_ << " exchanges, " << exchangeSeconds_
            << " s receiving and sending, of which " << interpolateSeconds_
            << " s interpolating to the particles" << endl;
    }

    int64_t exchanges() const { return step_; }
};

}

#endif
