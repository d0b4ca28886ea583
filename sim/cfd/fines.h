/* fines.h -- fines as Lagrangian parcels through a frozen grain pack.
 *
 * What a parcel is.  Many fines of one diameter d_f and density rho_f,
 * m_parcel kg of them, moving as one point: the fine at the parcel's
 * centre.  The parcel count is the resolution: every book is an integer
 * count of parcels, so mass = count * m_parcel exactly, and the answer
 * converges as m_parcel falls.
 *
 * Inputs, plain data.  The grid of the fluid (n[3], lo..hi, periodic[3],
 * cell c = i + nx (j + ny k), the same as cfd.h); the frozen pack as a
 * struct cfd_pack (copied: the caller's arrays may go after fines_new /
 * fines_set_pack); per cell the superficial velocity U (m/s, interleaved
 * U[3 c + a]) and the fluid fraction alpha, handed in by fines_set_flow
 * (the caller computes them from its solved pressure).  A parcel sees the
 * interstitial velocity u = U / alpha of the cell it is in, constant over
 * the cell.  Before the first fines_set_flow the fluid is at rest, alpha 1.
 *
 * Forces.  Drag m (u - v) f(Re) / tau with tau = rho_f d_f^2 / (18 mu),
 * Re = rho |u - v| d_f / mu and f = 1 (Stokes) for Re <= 0.1, the
 * Schiller-Naumann f = 1 + 0.15 Re^0.687 above (fines_drag_factor); gravity
 * and buoyancy together as m g (1 - rho / rho_f).  The pressure-gradient
 * and added-mass forces are left out: for a fine of d_f in a pack of
 * permeability k the first is d_f^2 / (18 k) of the drag (a few per cent at
 * 10 um and 100 D), the second vanishes in steady flow.  Adhesion acts only
 * at a contact (below).  The drag is integrated exactly over each sub-step
 * with f frozen at its start: v relaxes as v_inf + (v0 - v_inf) e^(-t/tau_f)
 * toward v_inf = u + tau_f g', tau_f = tau / f, and x is the exact integral
 * of that, so any step is stable and a step of 100 tau lands on the
 * terminal velocity; the terminal speed with the Reynolds-dependent f is
 * the fixed point of the successive steps (a contraction: d ln f / d ln Re
 * < 0.69).  Sub-steps bound the displacement to max_move, the geometric
 * resolution (not the relaxation time).
 *
 * Contact with the pack.  The grains (radius r_g) are binned once per pack
 * in cubic bins of side at least 2 r_max + d_f + max_move, so the 27 bins
 * around a sub-step's start hold every grain its segment can touch; the
 * segment is tested against those grains' contact spheres (radius r_g +
 * d_f / 2, periodic images where the pack is periodic).  The first hit is a
 * contact.
 *
 * The flow goes round the grains.  A cell's velocity is uniform, so a
 * straight step runs into grains; the fluid at a grain has no normal
 * velocity, and a fine that does not stick is carried along the surface.
 * So at a contact the rest of the sub-step's *free* displacement (the
 * drag-integrated one, i.e. the fluid's, not what was left after earlier
 * contacts) is projected onto the cone of directions that enter none of
 * the grains touched in this sub-step (one grain: its tangent plane; two:
 * the plane or their crease, the line n1 x n2; three: the corner), and
 * multiplied by 3/2, the surface speed of potential flow round a sphere
 * (Lamb, Hydrodynamics, sec. 92: u_theta = 3/2 U sin(theta) at r = a): the
 * fluid deflected by a grain speeds up past it, so the mean speed along
 * the flow stays near u (a tracer's mean residence time is the pore
 * volume over the flow, L / u).  The grains touched are not hit again
 * within the sub-step (the projected motion enters none of them).  A
 * parcel with no admissible motion left (a corner: three grains, or a
 * crease across the flow) is walled in, in a pocket that the real flow,
 * which leaves every pore through its throats, does not hold fines in:
 * it leaves the way the fluid does, through the most open way out of its
 * pore.  Of 26 directions (the cube's faces, edges and corners, turned by
 * a random rotation each time) that enter none of the grains touched, it
 * takes the one with the largest clear run D (up to the largest grain
 * radius) times 1 + cos(angle to the flow) (the fluid leaves a pore
 * through its downstream throats; never straight back), for the rest of
 * the sub-step's length or D if shorter (books.walled counts these).  Up
 * to MAX_CONTACTS (6) contacts per sub-step, then it stops at the last.
 * Measured in a dense random pack (porosity 0.31, tests/sim/test_fines.c):
 * with no capture, a pulse crosses in 1.16 L / u and a steady feed's
 * suspended concentration is 1.14-1.19 times the feed's in every slice;
 * with the earlier rule (slide with the remaining displacement, keeping
 * its length, then wait at the 4th contact and, after 8 such sub-steps,
 * pass one sub-step through the grains) it was 2.9 L / u and 2.5-3.2
 * times the feed.  A parcel sliding round one grain gets one capture
 * chance from it, not one per sub-step (it remembers the last grain).
 *
 * Local throat.  At a contact at point P of grain g (outward normal n) the
 * throat d_t is the constriction of the pore face the fine is entering:
 * the face of g and the two grains whose surfaces are nearest P (from the
 * 27 bins around P).  When that triangle of centres is acute, d_t is the
 * diameter of the circle at its circumcentre clear of the three surfaces
 * (exact for equal grains, a little small for unequal ones); when it is
 * obtuse, or only one neighbour is near, the constriction is the gap of
 * its longest edge, d_t = that gap; capped at one bin side (open pore).
 * It is a property of the pack at that point, not a global factor: in the
 * dense random test pack it runs from 0.08 (10 %) through 0.18 (median) to
 * 0.35 (90 %) grain diameters.  fines_throat returns it for any grain and
 * direction.
 *
 * Capture (enum fines_mech), decided at each new contact, in this order.
 * Which face a fine passes.  A contact samples the pore faces by area (a
 * straight path meets the grains where they are), but the fines ride the
 * flow, and the flux per unit area through a constriction of d_t goes as
 * d_t^2 (Poiseuille's mean speed): so the fine is taken into the face it
 * met, and tested against that throat for straining and bridging, with
 * the chance d_t^2 / <d_t^2> (capped at 1), <d_t^2> the pack's mean
 * square local throat over THROAT_SAMPLES random points of its grains
 * (fines.c).  A face closed by overlapping grains (d_t 0) takes none;
 * without this a pack compressed to porosity 0.29 strained 10 um fines at
 * 3 % of all contacts, on faces that carry no flow.
 *   STRAIN  d_f >= d_t: the fine does not fit the throat of the face it
 *           went into (pure geometry).  Also a fine
 *           pressed into the junction of two grains whose surfaces are
 *           closer than d_f (sliding on one, it meets the other within the
 *           sub-step: straining at grain junctions), but only when the
 *           collision draw below says it reached the surface: the cell's
 *           uniform velocity drives every sliding parcel into the
 *           junctions ahead of it, where the real flow slows to nothing
 *           and carries in only the fines that touch the grains.
 *   BRIDGE  bridge_ratio d_t < d_f < d_t (bridge_ratio 0.1: the paper's
 *           onset; no bridge below it), with the chance that enough other
 *           fines arrive at the same constriction together to arch across
 *           it (bridging is a crowd effect: Ramachandran and Fogler, J.
 *           Fluid Mech. 385, 1999, who saw arches of 2-3 particles at
 *           d_f/d_t of 0.3-0.5, i.e. about d_t / d_f of them).  The law
 *           (fines_bridge_prob): an arch needs k = ceil(d_t / d_f) fines
 *           side by side to span the throat, so m = k - 1 fines
 *           besides this one at the throat's plane within the time one
 *           fine takes to pass it (its own diameter at the flow's speed),
 *           so the others come from the fluid slab d_f thick across the
 *           throat's area pi d_t^2 / 4: a Poisson count of mean
 *               nbar = n_f (pi / 4) d_t^2 d_f,
 *           and P_bridge = P(count >= m) (the regularised incomplete
 *           gamma function P(m, nbar)).  n_f is the local
 *           number concentration of suspended fines (per m3 of fluid) in
 *           the parcel's slice of cells across the flow (all cells of its
 *           cell's column index along x), the previous fines_step's time
 *           average: every parcel adds the time it spent in the slice,
 *           times its m_parcel / (rho_f pi d_f^3 / 6) fines, over dt and
 *           the slice's fluid volume (a snapshot at the step's start would
 *           put a whole step's injection in the inlet cell).  The kernel
 *           is the slice, not the cell, because the law is convex in n_f
 *           (P ~ nbar^m at small nbar): a noisy estimate raises the mean
 *           P (Jensen), and a cell holds a few parcels per step, so per
 *           cell the bridged share grew as the parcels got heavier (0.063
 *           at 1000 parcels against 0.039 at 4000 in the test pack; per
 *           slice 0.027 and 0.029).  It lags one step, so keep
 *           dt short against the time fines take to cross the bed (exact
 *           for a steady feed).  A parcel stands
 *           for its fines, so the law reads the fines' concentration, not
 *           parcel coincidences, and the answer converges with the parcel
 *           count.  No fitted knob: the earlier fixed p_bridge is gone.
 *   ATTACH  the fine reached the grain's surface and adhesion beats the
 *           drag there.  Reaching the surface is the single-collector
 *           contact efficiency eta of colloid filtration theory
 *           (Tufenkji and Elimelech, Environ. Sci. Technol. 38, 529, 2004:
 *           eta = eta_D + eta_I + eta_G, Brownian diffusion, interception
 *           and sedimentation in Happel's sphere-in-cell flow, from the
 *           local superficial speed |U|, fluid fraction eps, grain
 *           diameter d_c, mu, d_f, the density difference, the temperature
 *           and the Hamaker constant; fines_collision_eff), or a fixed eta
 *           (`collision`, for tests).  A bed of such collectors removes
 *           fines at lambda_c = 3 (1 - eps) eta / (2 d_c) per unit length
 *           along the flow, so a contact is a collision with the chance
 *           1 - exp(-lambda_c s), s the parcel's advance along the flow
 *           since its last draw: the geometry of a straight path between
 *           grains (which hits every grain in its way) does not set the
 *           rate, the approach flow does, and the rate is the theory's
 *           whatever the contact count.  Viscosity and rate enter through
 *           eta (eta_D ~ (mu U)^-0.715, eta_G ~ (mu U)^-1.11, eta_I ~
 *           (mu U)^-0.125: slower, thinner flow, more collisions).  A
 *           colliding fine then sticks when F_adh > wall_factor 3 pi mu
 *           d_f f(Re) |u| and |u| < u_detach (a fine released by the flow
 *           does not stick again at the next grain while the flow stays
 *           above the critical velocity).  F_adh is f_adh if given, else
 *           the Hamaker sphere-plate force A d_f / (12 z0^2);
 *   LAMBDA  the constant-lambda limit, instead of the three above when
 *           capture = FINES_CAP_LAMBDA: each parcel draws an exponential
 *           free path of mean 1 / lambda at injection and is captured
 *           exactly where its path length uses it up (Herzig's
 *           c = c0 exp(-lambda x) along a straight path), whatever the
 *           step.
 * Bridges are never released once formed.  A closed arch in a converging
 * throat is a keystone: the drag pushes it into the constriction and the
 * grains take the thrust as normal force, so it does not fail by drag
 * against its adhesion (at the V5 point the pressure drop across one
 * throat, about 3 kPa on pi d_t^2 / 4, is 5e-6 N, a hundred times the
 * 5e-8 N Hamaker force of one fine: a law "drag above adhesion" on the
 * closed arch would release every arch).  Closed arches fail when the
 * friction at their ends slips or when the flow reverses or pulses
 * (Ramachandran and Fogler 1999); neither is built.
 * Arches that fail (params.arch; the tier's [fines] pore_blocking =
 * arch).  Before it closes, an arch is fines gathering across the throat
 * in the flowing fluid: the flow still passes it, so its load is the
 * drag on its fines, not the pressure drop on a shut throat, and what
 * holds them there is their adhesion to the grains at its two ends.
 * Ramachandran and Fogler (J. Fluid Mech. 385, 1999) saw arches form
 * only when enough particles met at the constriction together (the crowd
 * law above), and saw bridges break and form again under the flow; here
 * the arch that the crowd law forms holds only when
 *     k F_d <= 2 F_adh,
 *     F_d = wall_factor 3 pi mu d_f f(Re) u_t,
 *     u_t = |u| (d_t^2 / <d_t^2>_faces) / (1 - s),
 * k = ceil(d_t / d_f) its fines, F_d the drag on one at a wall (the
 * attachment law's), u_t the fluid's speed through that throat (the
 * throats of a slice share the pressure drop, so the Poiseuille mean
 * speed goes as d_t^2, scaled so that a throat of the faces' mean d_t^2
 * has the cell's interstitial |u|; the flow the slice's shut throats no
 * longer take, its share s (the cake's, below), goes through the open
 * ones, at most 100 times faster), F_adh the adhesion of one fine (the
 * same Hamaker sphere-plate force).  Friction at its ends is not
 * counted: a chord of fines across a throat of three grains has nothing
 * to lean on out of its own plane until it closes.  An arch that fails
 * is not formed: its fines go on (books.broken) and may bridge a throat
 * downstream where the drag is less (the arches re-form further in).
 * This responds to the local drag (mu, the rate, the throat's size and
 * how much of its slice is already shut), not to a knob: at the V5 point
 * (10 mPa.s, |u| about 0.05 m/s) one fine's F_d is about 9e-8 N against
 * F_adh 5e-8 N, so only arches in throats well below the mean hold; at
 * 1 mPa.s ten times more do; and as a slice shuts, the open throats'
 * faster flow stops new arches forming there (the blocking saturates).
 * With params.arch 0 every arch the crowd law forms holds.
 * Detachment: fines_set_flow releases every ATTACHed parcel whose cell's
 * |u| exceeds u_detach (> 0; 0 never); strained and bridged fines stay.
 * Drag release (params.release; the tier's [fines] release = on).  Two
 * kinds of retained fines are held by adhesion, not by geometry: an
 * attached fine (one contact) and a fine wedged in the junction of two
 * grains closer than d_f (two contacts: the ring of the junction is not
 * a hole it cannot pass, the flow can roll or slide it along and out of
 * the ring).  Straining in grain junctions falls as the flow rises
 * because the drag takes the fines out of them (Bradford, Torkzaban and
 * Walker, Water Res. 41, 3012, 2007; Torkzaban, Bradford and Walker,
 * Langmuir 23, 9652, 2007; Johnson, Li and Tong, Environ. Sci. Technol.
 * 41, 1279, 2007), and a retained fine is released once the flow at it
 * passes its critical velocity, so that a pore holds at most the
 * deposit at which its narrowing speeds the flow up to that velocity
 * (the maximum retention function of Bedrikovetsky et al., Transp.
 * Porous Med. 86, 353, 2011).  Here both use the attachment law's own
 * balance: a fine held at n contacts stays while
 *     n F_adh > wall_factor 3 pi mu d_f f(Re) |u|
 * (fines_drag_holds; n = 1 is exactly the attachment test), so its
 * critical speed is u_c = n F_adh / (wall_factor 3 pi mu d_f) in the
 * Stokes range: with the Hamaker 5.2e-8 N of a 10 um fine at 10 mPa.s,
 * 0.032 m/s attached and 0.065 m/s wedged.  A fine pressed into a
 * junction where the balance fails is not strained there and goes on
 * (books.swept); at every fines_set_flow the attached and wedged fines
 * whose cell's |u| now fails it are released (books.detached), with the
 * throats a wedged one shut opened again.  |u| is the cell's interstitial
 * speed, as in the attachment law: the slower flow inside a junction is
 * not resolved, so the release is an upper bound on what the drag takes.
 * Fines strained at a throat they do not fit, bridged, caked or stopped
 * at a jammed cell are held by geometry and stay.  With params.release 0
 * every wedged fine holds (and ATTACH release is by u_detach only).
 * A retained parcel keeps where it stopped (x, its cell, the grain, the
 * local throat, the time) and why (mech).
 *
 * Boundaries.  x is the flow axis: a parcel past hi[0] is out through the
 * outlet, one back past lo[0] out through the inlet.  Across the flow an
 * axis flagged periodic wraps, otherwise its faces are walls that reflect
 * the parcel.
 *
 * Deposits narrow the throats (filter ripening, the paper's blocking of
 * pore throats).  A retained fine is solid that later fines meet: the
 * retained volume of a cell (its parcels times m_parcel / rho_f) coats
 * the grains centred in it, a layer of delta = volume / their surface,
 * so every grain of the cell is r_g + delta to the fines: in the contact
 * spheres, in the local throat (a throat of the cell's grains narrows by
 * 2 delta; the flux share d_t^2 / <d_t^2> keeps the clean pack's
 * <d_t^2>, so a narrowed face also takes fewer fines) and in the junction
 * gaps.  delta is updated after each fines_step and each release.  Per
 * cell, not per grain: delta is then the deposited mass's, whatever the
 * parcel count (one parcel of the tier's 4000 on one grain would be a
 * 4 um layer), and the books stay the parcels'.  The layer is uniform
 * over the grains; a deposit that sits in the throat it blocked (an
 * arch) closes that throat more than its volume spread says: that is
 * "Pore blocking" below.
 *
 * Pore blocking (the paper's blocking of pore throats).  A bridged or
 * strained fine does more than coat: it shuts the throat it sits in, and
 * a shut face carries no flow.  The books, per cell:
 *   throats  the pore faces of the cell's grains, from the pack itself.
 *            The pores of a grain pack are the tetrahedra of its
 *            (Delaunay-like) tessellation, each closed by 4 triangular
 *            faces (the pore network's coordination z = 4), each face
 *            shared by 3 grains and 2 pores.  set_pack counts, on
 *            FACE_GRAINS (128) grains, the distinct faces met over
 *            FACE_DIRS (512) directions (the face at a point is the grain
 *            and its two nearest surfaces, as the local throat), and the
 *            distinct neighbours n_e.  A grain of a tessellation is in
 *            3 n_e - 6 faces (its neighbours' triangulated sphere), a
 *            third of each its own: n_e - 2 throats a grain.  The faces
 *            found directly fall 12-20 % short of 3 n_e - 6 (the
 *            smallest are missed: 24 against 29 in the test pack), so the
 *            count is from n_e; n_e itself, from nearest surfaces, is a
 *            lower bound (11.7 in the test pack of solid fraction 0.52,
 *            where Voronoi counts run near 14), so the throats err few
 *            and the shut shares high.  A cell has its grains times
 *            n_e - 2 (fines_network, fines_throats).  Faces closed by
 *            touching grains (d_t 0) are throats of conductance 0.
 *   shut     a bridged parcel is m_parcel / m_fine fines in arches of
 *            k = ceil(d_t / d_f) across one throat each, so it shuts
 *            fines / k throats; a parcel strained at a throat it does not
 *            fit (d_f >= d_t) shuts one per fine; a fine wedged in a
 *            junction (d_t > d_f: the crevice, out of the flow), strained
 *            on the cake (below) or attached shuts none (fines_shut: the
 *            count).  No more are shut in a slice across the flow than it
 *            has throats of the kind (the faces' share with 0 < d_t <= d_f
 *            for straining, d_f < d_t < d_f / bridge_ratio for bridging,
 *            over its throats): fines strained beyond that pile into
 *            throats already shut.  Linear in the retained mass, so the books converge
 *            with the parcel count as the coating does
 *            (tests/sim/test_fines.c).
 *   the law  Kirkpatrick's effective medium for a bond network (Rev. Mod.
 *            Phys. 45, 574, 1973): the medium conductance g_m of bonds
 *            of conductances g on a lattice of coordination z solves
 *                < (g_m - g) / (g + (z/2 - 1) g_m) > = 0
 *            (fines_emt_medium); with all bonds equal and a share p cut,
 *            k / k0 = 1 - p z / (z - 2) (fines_emt_perm), 0 at p = 2 / z.
 *            Here g = d_t^4 (a throat's Poiseuille conductance) over the
 *            faces found on the pack, and the throats shut are the ones
 *            the fines sit in, of their own d_t: the conductance-weighted
 *            version.  Cutting a bond of g moves the medium by
 *                dg_m / g_m = -W(g) / n,
 *                W(g) = (z/2) g / ((z/2 - 1)(g + (z/2 - 1) g_m)) / (g_m D),
 *            D = < (z/2) g / (g + (z/2 - 1) g_m)^2 >, the law linearised
 *            about the clean medium (fines_emt_weight; for equal bonds W =
 *            z / (z - 2) and it is Kirkpatrick's line exactly).  So a
 *            cell's block b = sum of W over the shut throats / the
 *            throats, and k / k0 = 1 - b, floored by the caller (the
 *            tier: the k of a cake of the fines at random close packing,
 *            0.36, by Kozeny-Carman, about 0.003 of the pack's; the flow
 *            must stay solvable).  b is
 *            taken over the cell's slice across the flow (all cells of
 *            its x index), as the bridging law's concentration: a parcel
 *            is far more fines than a cell has throats (the V6 scene's
 *            parcels are 1530 fines, a cell of its grid about 330
 *            throats), so per cell one bridged parcel put its cell at the
 *            floor and the 4000-parcel answer was the parcels' lumps (99
 *            % loss, 76 cells at the floor), not the mass's.  A fine strained at a
 *            throat of 10 um where the faces' mean is near 50 um weighs
 *            (10 / 50)^4 of a mean one: shut, it barely moves k.
 *   the cake later fines taken into a face (the flux draw above) meet a
 *            shut one with the chance s of the slice's flow that went
 *            through its shut throats (sum of d_t^2 / <d_t^2> over them /
 *            its throats, at most 1): its d_t is 0 for them (stored so),
 *            and they are strained on the fines that close it
 *            (books.caked).  The arch is taken to pass its clean share of
 *            fines: an upper bound, the flow through an arch being small,
 *            not nil.  Such a fine shuts nothing more.  Only with
 *            params.cake set (off by default).  With params.arch the
 *            shut throats take only their real share of the flow, and
 *            the fines with it: a shut throat is a plug of the fines at
 *            porosity 0.36, of conductance r = 32 k_c / d_t^2 of the open
 *            throat's (Kozeny-Carman's k_c = d_f^2 phi^3 / (180 (1 -
 *            phi)^2) against a Poiseuille tube's d_t^2 / 32), r =
 *            0.0203 (d_f / d_t)^2 at the faces' mean d_t^2, so a fine
 *            meets a shut face with the chance s r / (1 - s + s r):
 *            about 0 while the slice has open throats, 1 when it has
 *            none.  With the clean share s the cake held V5's front at
 *            0.23 L (0.52 L with the real share).
 * The flow sees it through cfd_set_fraction_k (a factor per cell on the
 * closure's k); retired handles carry b and s (fines_set_carried_block)
 * as they carry their deposits.
 *
 * The pores' room.  A cell cannot hold more solid than its pores: the
 * retained fines in it (this handle's and the carried) stop at PHI_JAM
 * (0.64) of its clean pore volume, random close packing of equal spheres
 * (Scott and Kilgour, J. Phys. D 2, 863, 1969), the densest a random
 * heap of fines reaches without ordering.  A parcel to be retained in a
 * full cell is strained at the face of its jammed fines instead: the
 * pores of a packing of spheres of d_f pass nothing of d_f (its throats
 * are about 0.15 d_f), so a fine arriving at a jammed cell stops against
 * it, upstream.  It is retained in the nearest cell upstream along its
 * row (same y, z) with room, at that cell's downstream face, by
 * straining, shutting no throat (books.jammed): the cake grows back
 * toward the inlet.  When no cell upstream has room (the row is jammed
 * to the inlet) the fine cannot have come in: it stays upstream of the
 * pack, with the fines at the inlet face, and is booked out through the
 * inlet (books.turned, counted in out_inlet).  (A parcel still moving
 * in jammed cells is an artefact of the cell-uniform coat; letting it go
 * on made the clogging scene of test_fracsim_cfddem_lift step parcels
 * that could not stop anywhere for minutes.)  So no cell
 * ever holds more than PHI_JAM of its pores, in whole parcels: the
 * deposit of a cell fed beyond that is floor(PHI_JAM pore / vp)
 * parcels.  The pore volume is the caller's (fines_set_pores, e.g. the
 * flow's fluid fraction times the cell volume) or, by default, the
 * share of a lattice of 8^3 points per cell outside the bare grains
 * (fines_pores), computed at the first capture after each new pack.
 *
 * Two-way coupling.  fines_deposit gives per cell the solid volume of the
 * retained fines (m3: retained count * m_parcel / rho_f), so the caller can
 * lower that cell's fluid fraction (cfd_set_fraction) and re-solve.
 *
 * Work.  fines_step moves only the suspended parcels (an index list): with
 * none suspended it does nothing.  books.moves counts parcel sub-steps.
 *
 * Memory and determinism.  fines_new allocates everything: the parcel
 * slots (capacity, suspended + retained at once; a parcel out of the box
 * frees its slot), the bins, the flow copy.  fines_set_pack re-bins and
 * allocates (outside the hot loop); fines_set_flow, fines_inject,
 * fines_add and fines_step allocate nothing.  One seeded random stream
 * (splitmix64) per handle, used in parcel order: the same seed and calls
 * give the same parcels, bit for bit.  No global state.  Errors: 0 (or a
 * count) or a negative fr_err code, with a one-line message in err (may be
 * NULL). */
#ifndef FR_FINES_H
#define FR_FINES_H

#include <stddef.h>
#include <stdint.h>
#include "cfd.h"

enum fines_state {
	FINES_FREE      = 0,   /* an unused slot */
	FINES_SUSPENDED = 1,
	FINES_RETAINED  = 2,
};

enum fines_mech {
	FINES_NONE   = 0,
	FINES_STRAIN = 1,
	FINES_BRIDGE = 2,
	FINES_ATTACH = 3,
	FINES_LAMBDA = 4,
	FINES_NMECH  = 5,
};

/* Which capture laws run (a bit set); 0 means FINES_CAP_PHYSICAL. */
enum fines_capture {
	FINES_CAP_STRAIN   = 1,
	FINES_CAP_BRIDGE   = 2,
	FINES_CAP_ATTACH   = 4,
	FINES_CAP_PHYSICAL = 7,
	FINES_CAP_LAMBDA   = 8,   /* alone: the constant-lambda limit */
};

struct fines_params {
	int      n[3];            /* cells, as the fluid grid; each >= 1 */
	double   lo[3], hi[3];    /* box, m; x is the flow axis */
	int      periodic[3];     /* y, z: periodic or walls (x never wraps) */
	double   mu, rho;         /* fluid, Pa s and kg/m3, > 0 */
	double   g[3];            /* gravity, m/s2 (e.g. {0, 0, -9.81}) */
	double   d_f, rho_f;      /* fines diameter (m) and density, > 0 */
	double   f_adh;           /* adhesion force at contact, N; 0: Hamaker */
	double   hamaker, z0;     /* J and m; z0 0: 0.4 nm; hamaker 0: no
				   * Hamaker adhesion, and 1e-20 J in eta */
	double   wall_factor;     /* drag at a contact over free drag; 0: 1.7009
				   * (Goldman, Cox and Brenner 1967) */
	double   u_detach;        /* critical interstitial speed, m/s; 0: none */
	double   bridge_ratio;    /* d_f / d_t above which fines bridge; 0: 0.1 */
	double   collision;       /* fixed single-collector efficiency eta in
				   * (0, 1]; 0: Tufenkji-Elimelech from the flow */
	double   temp;            /* K, for Brownian diffusion; 0: 298.15 */
	unsigned capture;         /* enum fines_capture bits; 0: PHYSICAL */
	double   lambda;          /* 1/m, with FINES_CAP_LAMBDA, > 0 */
	double   m_parcel;        /* kg per parcel, > 0: the resolution */
	size_t   capacity;        /* parcel slots; 0: 65536 */
	int      cake;            /* 1: fines meeting a shut face are strained
				   * on it ("Pore blocking", the cake); 0 off */
	int      release;         /* 1: the fines adhesion holds (attached, and
				   * wedged in a junction) stay only while the
				   * drag is within their contacts' adhesion,
				   * and are released when it is not ("Drag
				   * release"); 0: wedged fines always hold */
	int      arch;            /* 1: an arch holds only while the drag on it
				   * is within its ends' adhesion ("Arches that
				   * fail"); 0: every arch holds */
	double   max_move;        /* longest sub-step, m; 0: a fifth of the
				   * smallest grain radius, or a quarter of the
				   * smallest cell side without a pack */
	uint64_t seed;
};

/* One slot.  x and v are the parcel's centre and velocity; for a retained
 * parcel x is where it stopped, grain the grain it stopped on (-1: none,
 * e.g. LAMBDA), d_t the local throat there (m, 0 if not computed), t the
 * time of capture (s since fines_new). */
struct fines_parcel {
	double x[3], v[3];
	int    state;     /* enum fines_state */
	int    mech;      /* enum fines_mech, FINES_NONE unless retained */
	int    held;      /* contacts whose adhesion holds it against the drag:
			   * 1 attached, 2 wedged in a junction, 0 held by
			   * the geometry (a throat, an arch, the cake) */
	long   grain;
	size_t cell;
	double d_t;
	double t;
};

/* Counts of parcels; mass is count * m_parcel.  injected = suspended +
 * retained + out_outlet + out_inlet at every moment, and retained =
 * sum of by_mech. */
struct fines_books {
	uint64_t injected, suspended, retained, out_outlet, out_inlet;
	uint64_t by_mech[FINES_NMECH];
	uint64_t detached;        /* releases so far (each also back in suspended) */
	uint64_t moves;           /* parcel sub-steps done so far */
	uint64_t contacts;        /* new grain contacts so far */
	uint64_t walled;          /* contacts that walled a parcel in (it left by
				   * the most open way out) */
	uint64_t caked;           /* strained on a shut face (in by_mech[STRAIN]) */
	uint64_t wedged;          /* strained in a junction of two grains closer
				   * than d_f (in by_mech[STRAIN]) */
	uint64_t swept;           /* fines pressed into a junction that the drag
				   * carried on at once (params.release) */
	uint64_t broken;          /* arches that formed and failed at once under
				   * the drag (params.arch); the fines went on */
	uint64_t jammed;          /* stopped at the face of a cell whose pores are
				   * full, in the cell upstream (in by_mech[STRAIN]) */
	uint64_t turned;          /* captures in a row jammed to the inlet: turned
				   * back, out through the inlet (in out_inlet;
				   * fines.h, "The pores' room") */
	double   m_parcel;
	double   time;            /* s simulated */
};

struct fines;

/* The drag correction f(Re): 1 for Re <= 0.1, 1 + 0.15 Re^0.687 above. */
double fines_drag_factor(double re);

/* The bridging law (above): the chance that a fine of d_f at a throat of
 * d_t, in fines at n_f per m3 of fluid, arches across it; 1 when d_f >=
 * d_t, 0 at or below ratio d_t. */
double fines_bridge_prob(double d_f, double d_t, double n_f, double ratio);

/* Tufenkji-Elimelech's single-collector contact efficiency eta0 (capped at
 * 1): fines of d_f (m) on grains of d_c in a bed of porosity eps, at the
 * superficial speed U (m/s), viscosity mu, drho_g = (rho_f - rho) g (N/m3),
 * temperature temp (K) and Hamaker constant (J).  1 when U <= 0. */
double fines_collision_eff(double d_f, double d_c, double eps, double U, double mu,
			   double drho_g, double temp, double hamaker);

/* The drag-release balance ("Drag release"): whether a fine of d_f held
 * by the adhesion f_adh (N) at each of `held` contacts stays in a fluid
 * of mu, rho at the interstitial speed u (m/s), with the wall factor wf
 * (0: 1.7009): held f_adh > wf 3 pi mu d_f f(Re) u.  1 stays, 0 goes. */
int fines_drag_holds(double d_f, double f_adh, int held, double mu, double rho, double u,
		     double wf);

/* The handle, with the pack binned (pk NULL or pk->n 0: no grains).  The
 * pack's box must be the grid's. */
struct fines *fines_new(const struct fines_params *p, const struct cfd_pack *pk,
			char *err, size_t errlen);
void          fines_free(struct fines *f);

/* A new frozen pack (re-binned; allocates).  Parcels keep their state;
 * a retained parcel's grain index still names a grain of the old pack. */
int fines_set_pack(struct fines *f, const struct cfd_pack *pk, char *err, size_t errlen);

/* The flow: U superficial, interleaved 3 per cell (m/s), alpha per cell in
 * (0, 1]; copied.  Releases the attached parcels whose cell's interstitial
 * speed now exceeds u_detach; returns how many (>= 0) or an error. */
int fines_set_flow(struct fines *f, const double *U, const double *alpha,
		   char *err, size_t errlen);

/* Inject `mass` kg at the inlet face (x just inside lo[0]), with the
 * fluid: each parcel enters through an inlet cell drawn by that cell's
 * share of the inflow (its U_x; uniform before any flow), at y and z
 * uniform over the cell's face, drawn again, up to 32 times, while they
 * land inside a grain (fines enter through the open area), at the local
 * fluid velocity.  Uniform over the face, a cell with half the mean
 * inflow got the mean share of fines and held twice the feed's
 * concentration.  Whole parcels: the remainder below m_parcel is carried to the
 * next call, so a rate injected in many calls is exact on the whole.
 * Returns the parcels injected, or FR_ERANGE (nothing injected) when the
 * slots would not hold them. */
long fines_inject(struct fines *f, double mass, char *err, size_t errlen);

/* The injected mass not yet a whole parcel (kg), which the next
 * fines_inject adds to its own; a caller retiring the handle hands it to
 * the next one (fines_inject of it makes no parcel and keeps it). */
double fines_pending(const struct fines *f);

/* One parcel at x (inside the box) with velocity v (NULL: the fluid's);
 * returns its slot index, or an error. */
long fines_add(struct fines *f, const double x[3], const double v[3],
	       char *err, size_t errlen);

/* n parcels released from a slab face (erosion.h) into the wall cell
 * `cell` (its layer next to the face z = lo[2] or hi[2]): x and y
 * uniform over the cell, drawn again up to 32 times while inside a
 * grain, the centre d_f / 2 off the face, at the fluid's velocity.
 * Counted as injected in the books (the caller keeps the eroded share).
 * Returns n, or FR_ERANGE (nothing added) when the slots would not hold
 * them, FR_EINVAL for a cell not next to a face. */
long fines_add_wall(struct fines *f, size_t cell, long n, char *err, size_t errlen);

/* Move the suspended parcels over dt (s, > 0). */
int fines_step(struct fines *f, double dt, char *err, size_t errlen);

void fines_books(const struct fines *f, struct fines_books *b);

/* The slots, length *n (the capacity); FINES_FREE ones are unused. */
const struct fines_parcel *fines_parcels(const struct fines *f, size_t *n);

/* Deposits in the pack that are not this handle's parcels (e.g. a
 * previous handle's), m3 of solid per cell, length the cell count:
 * copied, they coat the grains as the handle's own do (not in the books
 * nor in fines_deposit). */
int fines_set_carried(struct fines *f, const double *vol, char *err, size_t errlen);

/* Suspended fines per m3 of fluid per cell, the last fines_step's time
 * average (what the bridging law reads); length the cell count. */
const double *fines_conc(const struct fines *f);

/* The clean pore volume of each cell, m3 (length the cell count), that
 * caps its deposits at PHI_JAM ("The pores' room"): copied, in [0, the
 * cell's volume]; it holds until the next pack (fines_set_pack), after
 * which the lattice estimate is used again unless set anew. */
int fines_set_pores(struct fines *f, const double *vol, char *err, size_t errlen);

/* The pore volumes in use (the caller's, or the lattice estimate). */
const double *fines_pores(const struct fines *f);

/* Retained solid volume per cell, m3, length the cell count. */
const double *fines_deposit(struct fines *f);

/* The retained mass (kg) in nbins equal slices along x over lo..hi,
 * into prof (length nbins); by one mechanism, or FINES_NONE for all. */
int fines_profile(const struct fines *f, int nbins, enum fines_mech mech,
		  double *prof, char *err, size_t errlen);

/* The local throat d_t (m) at the point of grain `grain` along the
 * outward direction n (normalised here); < 0 on a bad grain or n. */
double fines_throat(const struct fines *f, size_t grain, const double n[3]);

size_t fines_ngrains(const struct fines *f);

/* The pack's pore faces (fines.h, "Pore blocking"), per grain: faces
 * found (all, open), the distinct neighbours n_e, the throats (n_e - 2),
 * the pore network's coordination (4), the faces sampled and the clean
 * medium conductance (in units of the faces' mean d_t^2, squared). */
struct fines_network {
	double faces, open_faces, degree, throats_per_grain, z, faces_sampled, g_medium;
	double strain_share, bridge_share;   /* of the faces: 0 < d_t <= d_f, and
					      * d_f < d_t < d_f / bridge_ratio */
	double throat2;                      /* m2, the faces' mean d_t^2 */
};
void fines_network(const struct fines *f, struct fines_network *nw);

/* Kirkpatrick's effective medium (fines.h): the medium conductance of n
 * bonds g (>= 0) with coordination z > 2, and in *dfdg (may be NULL) D,
 * the mean of (z/2) g / (g + (z/2 - 1) g_m)^2; 0 when every g is 0. */
double fines_emt_medium(const double *g, size_t n, double z, double *dfdg);

/* The weight W of one cut bond of conductance g in that medium (dg_m /
 * g_m = -W / n); z / (z - 2) when gm or dfdg is not positive. */
double fines_emt_weight(double g, double gm, double dfdg, double z);

/* The equal-bond line 1 - p z / (z - 2), not below floor; 1 at p <= 0,
 * floor for z <= 2. */
double fines_emt_perm(double p, double z, double floor);

/* Per cell (length the cell count): the throats, and the count shut by
 * this handle's parcels (not the carried). */
const double *fines_throats(const struct fines *f);
const double *fines_shut(const struct fines *f);

/* Per cell, this handle's and the carried: the block b (k / k0 = 1 - b,
 * b >= 0) and the share s in [0, 1] of the flow through shut throats;
 * either array may be NULL, not both. */
int fines_block(const struct fines *f, double *b, double *s, char *err, size_t errlen);

/* Blocks from before this handle (a retired one's), b >= 0 and s in [0,
 * 1] per cell (a re-settled pack has other throats; the shares carry):
 * copied, they count in fines_block and the cake as its own do. */
int fines_set_carried_block(struct fines *f, const double *b, const double *s, char *err,
			    size_t errlen);

#endif
