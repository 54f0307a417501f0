// The look the beltnav plots share (the live plots and the report's whole-walk figure): grey
// axes and a light grid, so a report's figures read as the workstation's.
#pragma once

#include <qcustomplot.h>

namespace beltnav::widgets {

inline void styleAxes(QCPAxisRect* rect) {
    for (QCPAxis* a : {rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft)}) {
        a->setBasePen(QPen(QColor(0x88, 0x88, 0x88)));
        a->setTickPen(QPen(QColor(0x88, 0x88, 0x88)));
        a->setSubTickPen(QPen(QColor(0xaa, 0xaa, 0xaa)));
        a->grid()->setPen(QPen(QColor(0xe3, 0xe3, 0xe3)));
        a->setTickLabelColor(QColor(0x44, 0x44, 0x44));
        a->setLabelColor(QColor(0x33, 0x33, 0x33));
    }
}

}  // namespace beltnav::widgets
