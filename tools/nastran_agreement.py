"""The NASTRAN import's agreement table: MYSTRAN runs of the tests' decks, imported with
`apcs-fe`'s reader, against Euler-Bernoulli, the tip-mass frequency equation, MYSTRAN's
MPFACTOR, CalculiX and the built-in frame FE (docs/FE.md, section NASTRAN).

    .venv/bin/python tools/nastran_agreement.py [--out DIR]

Needs MYSTRAN (scripts/bootstrap installs it) and ccx (scripts/install-ccx). About 30 s.
"""
import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import scipy.integrate
import scipy.optimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import test_nastran as T  # noqa: E402
from fe_decks import ccx_plate_deck, nastran_plate_deck  # noqa: E402

from apcs_structures import frame, structures  # noqa: E402
from apcs_structures.calculix import import_calculix, run_ccx, write_deck  # noqa: E402
from apcs_structures.nastran import import_nastran  # noqa: E402
from apcs_structures.nastran_decks import read_mpfactor, run_mystran  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--out", type=Path, default=None)
out = parser.parse_args().out or Path(tempfile.mkdtemp(prefix="nastran_agreement_"))
out.mkdir(parents=True, exist_ok=True)
run = T.solved(out, T.beam_model(), 10)
ms = import_nastran(run.deck, run.op2, [1], [0,0,0], 'beam').modal_set
rows=[]
for axis, inertia, hi, hs in ((1, T.I_BENDS_Y, 2, 1.0), (2, T.I_BENDS_Z, 1, -1.0)):
    modes=[k for k in range(ms.mode_count) if abs(ms.P[axis,k])>abs(ms.P[3-axis,k])][:4]
    for k,m in enumerate(modes):
        _, shape = T.eb_mode(k)
        p = T.MASS_PER_LENGTH*scipy.integrate.quad(shape,0,1,limit=200)[0]
        h = T.MASS_PER_LENGTH*scipy.integrate.quad(lambda x: x*shape(x),0,1,limit=200)[0]
        s=np.sign(ms.P[axis,m])*np.sign(p)
        rows.append((axis,k, ms.frequencies[m]/T.eb_omega(k,inertia)-1, s*ms.P[axis,m]/p-1, s*hs*ms.H[hi,m]/h-1))
print('beam: plane, k, df, dP, dH'); [print(' ', a, k, f'{df*100:+.3f}%  {dp*100:+.3f}%  {dh*100:+.3f}%') for a,k,df,dp,dh in rows]
f=read_mpfactor(run.f06); print('beam P vs -MPF max abs', np.abs(ms.P+f[:,:3].T).max(), 'of', np.abs(ms.P).max(), ' H', np.abs(ms.H+f[:,3:].T).max())
# tip
tip=0.3; mu=tip/(T.MASS_PER_LENGTH)
r2=T.solved(out, T.beam_model(tip_mass=tip), 6, name='tip'); m2=import_nastran(r2.deck,r2.op2,[1],[0,0,0],'t').modal_set
eq=lambda x: 1+math.cos(x)*math.cosh(x)+mu*x*(math.cos(x)*math.sinh(x)-math.sin(x)*math.cosh(x))
roots=[scipy.optimize.brentq(eq,a,b) for a,b in ((0.5,2.5),(2.5,5.5),(5.5,8.5))]
ym=[k for k in range(m2.mode_count) if abs(m2.P[1,k])>abs(m2.P[2,k])]
print('tip mass df:', [f'{(m2.frequencies[ym[k]]/((r)**2*math.sqrt(T.E*T.I_BENDS_Y/T.MASS_PER_LENGTH))-1)*100:+.3f}%' for k,r in enumerate(roots)])
# plate
d,root=nastran_plate_deck(out/'plate.bdf'); rp=run_mystran(d); mp=import_nastran(d,rp.op2,root,[0,0,0],'p').modal_set
fp=read_mpfactor(rp.f06); print('plate P vs -MPF', np.abs(mp.P+fp[:,:3].T).max(), 'of', np.abs(mp.P).max(), '; H vs -MPF (MYSTRAN defect)', np.abs(mp.H+fp[:,3:].T).max(), 'of', np.abs(mp.H).max())
cd=ccx_plate_deck(out/'plate.inp'); run_ccx(cd); th=import_calculix(cd,[0,0,0],'p')
for k in range(3):
    both=np.concatenate([th.P[:,k],th.H[:,k]]); mine=np.concatenate([mp.P[:,k],mp.H[:,k]]); s=np.sign(mine@both)
    print(f' plate vs ccx mode {k+1}: df {(mp.frequencies[k]/th.frequencies[k]-1)*100:+.2f}%  |dP|/|.| {np.linalg.norm(s*mp.P[:,k]-th.P[:,k])/np.linalg.norm(both)*100:.2f}%  |dH| {np.linalg.norm(s*mp.H[:,k]-th.H[:,k])/np.linalg.norm(both)*100:.2f}%')
# reflector
b=structures.reflector(); model=b.model; n=6
rr=T.solved(out, model, n, name='refl', subdivisions=4)
mr=import_nastran(rr.deck, rr.op2, [i+1 for i in model.fixed], b.origin, 'r', mass=rr.output4).modal_set
fr=frame.modal_set(model, n, origin=b.origin)
deck=write_deck(model, n, out/'refl_ccx.inp', subdivisions=4); run_ccx(deck); cr=import_calculix(deck, b.origin, 'r')
print('reflector: mode, f MYSTRAN, frame, ccx [Hz]; MYSTRAN vs frame df dP dH; vs ccx df dP dH')
for k in range(n):
    line=f' {k+1} {mr.frequencies[k]/2/np.pi:.3f} {fr.frequencies[k]/2/np.pi:.3f} {cr.frequencies[k]/2/np.pi:.3f}'
    for ref in (fr, cr):
        both=np.concatenate([ref.P[:,k],ref.H[:,k]]); mine=np.concatenate([mr.P[:,k],mr.H[:,k]]); s=np.sign(mine@both)
        line+=f' | {(mr.frequencies[k]/ref.frequencies[k]-1)*100:+.2f}% {np.linalg.norm(s*mr.P[:,k]-ref.P[:,k])/np.linalg.norm(ref.P[:,k])*100:.2f}% {np.linalg.norm(s*mr.H[:,k]-ref.H[:,k])/np.linalg.norm(ref.H[:,k])*100:.2f}%'
    print(line)
