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

    Schedules (PROTOCOL.md): lockstep, the DEM side waits for the gas of
    each step; overlapped, the link also sends the gas of the start time
    at the first exchange (step 0), and the DEM side then always runs with
    the gas of the previous step while this side solves the next.

\*---------------------------------------------------------------------------*/

#ifndef demLink_H
#define demLink_H

#include "fvCFD.H"
#include "couplingCloud.H"

#include "liggfoam/clocks.h"
#include "liggfoam/protocol.h"

#include <memory>

namespace Foam
{

class demLink
{
    std::unique_ptr<liggfoam::protocol::Channel> channel_;
    bool overlapped_ = false;
    double demDeltaT_ = 0;         // DEM step [s]
    double maxParticleCfl_ = 0;    // the largest |v| dt_DEM / d_p accepted
    int64_t step_ = 0;
    int64_t startStep_ = 0;  // the exchanges done before this run (a continued one: > 0)
    double exchangeSeconds_ = 0;
    double interpolateSeconds_ = 0;

    // Kept between exchanges, so that an exchange allocates nothing
    liggfoam::protocol::FrameView in_;    // the DEM side's frame, read in place
    std::vector<int64_t> ids_;            // its particle ids
    std::vector<double> px_, py_, radius_, force_, velocity_;  // several ranks: to scatter
    std::vector<double> scratch_;         // ranks other than the master: the gas

    static size_t frameBytes(size_t n, size_t cells)
    {
        return liggfoam::protocol::FrameBuilder::size_of
        (
            {{"id", 1, n}, {"u", 3, n}, {"gradp", 3, n}, {"eps_cell", 1, n}, {"eps_field", 1, cells}}
        );
    }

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
        label capacity,
        const std::string& schedule,
        scalar maxParticleCfl
    )
    :
        overlapped_(schedule == "overlapped"),
        demDeltaT_(demDeltaT),
        maxParticleCfl_(maxParticleCfl),
        // A run started later than 0 (continued from a time folder) has done
        // the exchanges of the steps before it
        step_(std::llround(runTime.value()/runTime.deltaTValue())),
        startStep_(step_)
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
        mine.schedule = schedule;
        mine.transport = p::Address::parse(address).tcp ? "stream" : "shm";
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
            if (p::both_share(mine, theirs))
            {
                // Frames for the most particles the DEM side will send
                channel_->share(frameBytes(theirs.capacity, g.nx*g.ny), "liggfoam-cfd-to-dem");
            }
        }
        catch (const p::ProtocolError& e)
        {
            fail(e.what());
        }
        Info<< "demLink: connected, " << mine.interval << " DEM steps per exchange, frames "
            << (channel_->shared() ? "in shared memory" : "through the socket") << nl << endl;
    }

    //- Receive the next exchange into the cloud; false when the DEM side ended
    bool receive(couplingCloud& cloud, const Time& runTime)
    {
        namespace p = liggfoam::protocol;
        const auto t0 = std::chrono::steady_clock::now();
        // The master reads the frame; every rank gets the particles.
        label more = 1;
        if (Pstream::master())
        {
            try
            {
                channel_->receive_view(in_, "DEM_TO_CFD of step " + std::to_string(step_ + 1));
                const p::FrameView& f = in_;
                if (f.kind == p::Kind::end)
                {
                    more = 0;
                }
                else
                {
                    const liggfoam::UniformGrid& g = cloud.grid();
                    const p::ParticlesFrame in =
                        p::read_particles(f, step_ + 1, {g.x0, g.x1, g.y0, maxParticleCfl_, demDeltaT_});
                    // Both clocks must name the same DEM step (liggfoam/clocks.h:
                    // the tolerance is a share of the DEM step, not round-off).
                    if (!liggfoam::same_dem_step(f.time, runTime.value(), demDeltaT_))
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
                    const uint64_t n = in.n;
                    ids_.assign(in.id, in.id + n);
                    const double* x = in.x;
                    const double* r = in.radius;
                    const double* fo = in.force;
                    if (Pstream::parRun())
                    {
                        px_.resize(n);
                        py_.resize(n);
                        for (uint64_t k = 0; k < n; ++k)
                        {
                            px_[k] = x[3*k];
                            py_[k] = x[3*k + 1];
                        }
                        radius_.assign(r, r + n);
                        force_.assign(fo, fo + 3*n);
                        velocity_.assign(in.v, in.v + 3*n);
                    }
                    else
                    {
                        cloud.setParticles(n, x, x + 1, 3, r, fo, ids_.data(), in.v);
                    }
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
        if (Pstream::parRun())
        {
            for (std::vector<double>* v : {&px_, &py_, &radius_, &force_, &velocity_})
            {
                List<scalar> list(v->begin(), v->end());
                Pstream::scatter(list);
                v->assign(list.begin(), list.end());
            }
            // Ids as doubles (exact below 2^53; LIGGGHTS's are ints)
            List<scalar> ids(ids_.begin(), ids_.end());
            Pstream::scatter(ids);
            ids_.resize(ids.size());
            for (label k = 0; k < ids.size(); ++k) ids_[k] = int64_t(ids[k]);
            cloud.setParticles
            (
                px_.size(), px_.data(), py_.data(), 1, radius_.data(), force_.data(), ids_.data(),
                velocity_.data()
            );
        }
        exchangeSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return true;
    }

    //- The gas at the particles and the porosity field after the step,
    //  laid out for sending (collective); post() sends it
    void prepare
    (
        const couplingCloud& cloud,
        const volVectorField& U,
        const volVectorField& gradP,
        const volScalarField& eps
    )
    {
        build(step_, U.time().value() - U.time().deltaTValue(), cloud, U, gradP, eps);
    }

    //- Send what prepare() laid out
    void post()
    {
        if (!Pstream::master()) return;
        const auto t0 = std::chrono::steady_clock::now();
        try
        {
            channel_->send_built(pending_, pendingBytes_, nullptr, "");
        }
        catch (const liggfoam::protocol::ProtocolError& err)
        {
            fail(err.what());
        }
        exchangeSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    //- The first exchange of this run (of a continued run too)
    bool firstExchange() const { return step_ == startStep_ + 1; }

    //- Overlapped schedule, first exchange: the gas of the start time at
    //  the first particles (step 0; a continued run: the start time's step,
    //  at the particles just received, as the DEM side then expects), before
    //  the first step is solved
    void sendInitial
    (
        const couplingCloud& cloud,
        const volVectorField& U,
        const volVectorField& gradP,
        const volScalarField& eps
    )
    {
        if (!overlapped_) return;
        build(startStep_, U.time().value(), cloud, U, gradP, eps);
        post();
    }

    bool overlapped() const { return overlapped_; }

private:

    uint8_t* pending_ = nullptr;  // the CFD_TO_DEM frame built, not yet sent
    size_t pendingBytes_ = 0;

    void build
    (
        int64_t step,
        double time,
        const couplingCloud& cloud,
        const volVectorField& U,
        const volVectorField& gradP,
        const volScalarField& eps
    )
    {
        namespace p = liggfoam::protocol;
        const auto t0 = std::chrono::steady_clock::now();
        // The master builds CFD_TO_DEM where it is sent from (the shared
        // region or the channel's buffer) and interpolates straight into it.
        const size_t n = cloud.size();
        const size_t cells = cloud.grid().nx*cloud.grid().ny;
        double *u, *g, *e, *field;
        std::unique_ptr<p::FrameBuilder> frame;
        if (Pstream::master())
        {
            pendingBytes_ = frameBytes(n, cells);
            // Lockstep: one half serves (the DEM side read the last frame before
            // sending this exchange's); overlapped: by parity
            pending_ = channel_->outgoing(overlapped_ ? step : 0, pendingBytes_);
            frame.reset(new p::FrameBuilder(pending_, pendingBytes_, p::Kind::cfd_to_dem, step, time, int64_t(n)));
            std::copy(ids_.begin(), ids_.end(), frame->ints("id", 1, n));
            u = frame->reals("u", 3, n);
            g = frame->reals("gradp", 3, n);
            e = frame->reals("eps_cell", 1, n);
            field = frame->reals("eps_field", 1, cells);
        }
        else
        {
            scratch_.resize(7*n + cells);
            u = scratch_.data();
            g = u + 3*n;
            e = g + 3*n;
            field = e + n;
        }
        cloud.interpolate(U, gradP, eps, u, g, e, field);  // collective
        if (frame) pendingBytes_ = frame->finish();
        interpolateSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

public:

    //- Stop the run: tell the DEM side why (ERROR frame), then FatalError
    [[noreturn]] void abort(const std::string& message)
    {
        fail(message);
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
        Info<< "demLink: " << step_ << " exchanges, " << exchangeSeconds_ + interpolateSeconds_
            << " s receiving and sending, of which " << interpolateSeconds_
            << " s interpolating to the particles" << endl;
    }

    int64_t exchanges() const { return step_; }
};

}

#endif
