// The liggfoam wire protocol, version 2 (coupling/PROTOCOL.md), as used by
// fix couple/socket (LIGGGHTS) and pcddFoam's coupled mode: frames
// (frame.h), the handshake (handshake.h) and the connection (channel.h).
// Header-only. Errors are ProtocolError exceptions with a message that
// names the peer and what went wrong.
#ifndef LIGGFOAM_PROTOCOL_H
#define LIGGFOAM_PROTOCOL_H

#include "liggfoam/channel.h"
#include "liggfoam/exchange_frames.h"
#include "liggfoam/frame.h"
#include "liggfoam/handshake.h"

#endif
