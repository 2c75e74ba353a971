format: cdpr-robot/1
cables: [ {anchor: [0, 0]
