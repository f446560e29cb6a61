#pragma once
/// daisy's own Cyclone DDS type for Image topics: a serialized image (a serdata) that holds its
/// pixels as the std::vector of a msg::Image.
///
/// Cyclone's generated type costs four copies of the pixels per hop: the writer serializes them,
/// the reader assembles the received fragments into one buffer, and a reader of plain messages
/// copies them out of it. With this type a written image's vector is sent in place (only the first
/// fragment, which also holds the other fields, is assembled), the fragments are copied once,
/// straight into the receiving vector, and that vector is moved to the reader's callback.
///
/// The wire form is Cyclone's and Fast DDS's (XCDR1 little endian written; plain XCDR1 and XCDR2 of
/// either byte order read), and the type name is the IDL's, so that these endpoints match the
/// generated ones by name (the type carries no XTypes type information).

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <string>

#include "transport/messages.hpp"

namespace daisy::transport::cyclonedds {

/// A new instance of daisy's Image type, owned by the caller until a topic takes it
/// (ddsi_sertype_free otherwise).
ddsi_sertype* newImageType();

/// The topic `name` over daisy's Image type in `participant`: an entity handle, or a negative
/// Cyclone return code. On success `type` is the topic's type, valid while the topic lives.
dds_entity_t createImageTopic(dds_entity_t participant, const std::string& name, const ddsi_sertype** type);

/// A serialized image for dds_writecdr on a writer of a topic of `type`, holding `image`'s pixels
/// (moved from `image`); nullptr when out of memory.
ddsi_serdata* imageSerdata(const ddsi_sertype* type, msg::Image&& image);

/// Fills `out` from a received serialized image of this type, taken from a reader's history: the
/// pixels are moved (no other reader shares it), or copied if more than the caller and the delivery
/// in progress hold it. False if `serdata` is of another type or a key only.
bool imageFromSerdata(ddsi_serdata* serdata, msg::Image& out);

}  // namespace daisy::transport::cyclonedds
