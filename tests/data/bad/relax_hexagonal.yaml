# expect: FILE:3:53: error: tissue.relax: 3 Lloyd iterations, but the lattice is hexagonal; relax applies to lattice: voronoi
vmflow: 1
tissue: {lattice: hexagonal, cells: [12, 8], relax: 3}
boundary: {plugin: periodic}
forces: [{plugin: area_perimeter}]
dissipation: {plugin: substrate}
integrator: {plugin: euler, dt: 0.01}
stages: [{until: 1}]
