"""The replay page's HTML, style and script (docs/outputs.md#replayhtml).

``render_page(data)`` puts the run's data (``replay.replay_data``) into the page as one
inline JSON block. Everything else is inline too: no script, style, font or image is
loaded from anywhere (the server-map tiles are ``data:`` PNGs inside the JSON).

The script exposes ``window.replay`` for scripted checks: ``setTime(t)``, ``time()``,
``state()`` (the counters and what is drawn at the current time, with the canvas
coordinates of each drawn frame and closure line), ``onlineTrack(v)`` (the
drawn online estimate of vehicle ``v``: ``[[t, x, y], ...]``) and ``rowOf(kind, i)``
(the row a hover shows).
"""

from __future__ import annotations

import json

PAGE = r"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'">
<title>cslam-sim replay: __TITLE__</title>
<style>
body{font:13px/1.35 system-ui,sans-serif;margin:0;background:#fafafa;color:#222}
header{padding:6px 12px;background:#23395d;color:#fff}
header b{font-size:15px}
#bar{display:flex;gap:8px;align-items:center;padding:6px 12px;background:#e8ecf2}
#slider{flex:1}
#main{display:flex;gap:10px;padding:8px 12px}
#side{width:290px;flex:none}
canvas{background:#fff;border:1px solid #ccc;display:block}
table.c{border-collapse:collapse;width:100%}
table.c td{padding:2px 4px;border-bottom:1px solid #eee}
table.c td.v{text-align:right;font-variant-numeric:tabular-nums}
.sw{display:inline-block;width:18px;height:4px;margin-right:5px;vertical-align:middle}
#tip{position:fixed;pointer-events:none;background:#fffff0;border:1px solid #999;padding:4px 6px;font:12px monospace;white-space:pre;display:none;z-index:9;max-width:420px}
h3{margin:10px 0 4px;font-size:13px}
.legend div{margin:1px 0}
</style></head><body>
<header><b>__TITLE__</b> <span id="sub"></span></header>
<div id="bar"><button id="play">&#9654; play</button>
<label>speed <select id="speed"><option>1</option><option>10</option><option selected>60</option><option>120</option><option>300</option><option>600</option></select>&times;</label>
<input id="slider" type="range" min="0" step="any" value="0"><span id="tlabel" style="width:150px;text-align:right;font-variant-numeric:tabular-nums"></span></div>
<div id="main"><div><canvas id="map" width="820" height="600"></canvas>
<canvas id="strip" width="820" height="120" style="margin-top:6px"></canvas></div>
<div id="side"><h3>at t</h3><table class="c" id="counters"></table>
<h3>legend</h3><div class="legend" id="legend"></div>
<p style="color:#666">Tracks: thin = true, dotted = DR, thick = the server's estimate as it knew it at t.
Lines between vehicles: frames on the air (faded: ended in the last minute). The strip shows each modem's
transmissions (upper half, grey) and receptions (lower half, coloured by fate) in a 20-minute window
(the part after t faded).
Hover a frame, closure or strip interval for its row.</p></div></div>
<div id="tip"></div>
<script type="application/json" id="replay-data">__DATA__</script>
<script>
"use strict";
(function(){
const D=JSON.parse(document.getElementById('replay-data').textContent);
const M=D.meta, V=M.vehicles, T0=0, T1=M.t_end;
const VC=['#1f77b4','#6a3d9a','#b8860b','#4d4d4d','#0e7c86','#a6761d','#e7298a','#66a61e','#386cb0','#7570b3'];
const CAUSE={ok:'#2ca02c',loss:'#ff7f0e',out_of_range:'#9467bd',collision:'#d62728',half_duplex:'#e377c2',
 crc:'#8c564b',queue_drop:'#7f7f7f',map_loss:'#17becf',pending:'#bcbd22'};
const FADE=60, WIN=600, AIR={ok:1,loss:1,out_of_range:1,collision:1,half_duplex:1,crc:1};
const vcol=v=>VC[V.indexOf(v)%VC.length];
function le(a,t){let lo=0,hi=a.length-1,r=-1;while(lo<=hi){const m=(lo+hi)>>1;if(a[m]<=t){r=m;lo=m+1}else hi=m-1}return r}
function wrap(a){return Math.atan2(Math.sin(a),Math.cos(a))}
// ---- online estimate ----
const est={};for(const k in D.estimates){const r=D.estimates[k];est[k]={t:r.map(x=>x[0]),p:r.map(x=>[x[1],x[2],x[3]])}}
const anchors={};for(const a of D.anchors){a.key=a.vehicle+'|'+a.product+'|'+a.index;(anchors[a.vehicle]=anchors[a.vehicle]||[]).push(a)}
for(const v in anchors)anchors[v].sort((p,q)=>p.t_anchor-q.t_anchor);
const byKey={};for(const a of D.anchors)byKey[a.key]=a;
function estAt(key,t){const e=est[key];if(!e)return null;const i=le(e.t,t);return i<0?null:e.p[i]}
function corrOf(e,d){const c=e[2]-d[2],s=Math.sin(c),k=Math.cos(c);return[e[0]-(k*d[0]-s*d[1]),e[1]-(s*d[0]+k*d[1]),c]}
function apply(c,x,y){const s=Math.sin(c[2]),k=Math.cos(c[2]);return[k*x-s*y+c[0],s*x+k*y+c[1]]}
function corrections(v,t){ // [[t_anchor, corr, anchor]] for the anchors the server holds at t
 const out=[];let last=null;
 for(const a of anchors[v]||[]){if(a.t_held>t)continue;const e=estAt(a.key,t);
  if(e){last=corrOf(e,a.dr);out.push([a.t_anchor,last,a])}else out.push([a.t_anchor,last||[0,0,0],a])}
 return out}
function corrAt(v,key,t){for(const c of corrections(v,t))if(c[2].key===key)return c[1];return null}
function anchorPos(v,idx,t){const key=v+'|bathy|'+idx,a=byKey[key];if(!a)return null;
 const c=corrAt(v,key,t);if(!c)return null;return apply(c,a.dr[0],a.dr[1])}
function onlineTrack(v,t){ // DR steps up to the latest held anchor, corrected by interpolated anchor corrections
 const tr=D.tracks[v],cs=corrections(v,t);if(!cs.length)return[];
 const ta=[tr.t[0]].concat(cs.map(c=>c[0])),ca=[[0,0,0]].concat(cs.map(c=>c[1]));
 const tEnd=Math.min(t,ta[ta.length-1]),out=[];
 for(let i=0;i<tr.t.length&&tr.t[i]<=tEnd;i++){const ts=tr.t[i];let j=le(ta,ts);if(j<0)j=0;
  let c=ca[j];if(j+1<ta.length&&ta[j+1]>ta[j]){const f=(ts-ta[j])/(ta[j+1]-ta[j]),n=ca[j+1];
   c=[c[0]+f*(n[0]-c[0]),c[1]+f*(n[1]-c[1]),c[2]+f*wrap(n[2]-c[2])]}
  const p=apply(c,tr.dr[0][i],tr.dr[1][i]);out.push([ts,p[0],p[1]])}
 return out}
function posAt(v,t){const tr=D.tracks[v];let i=le(tr.t,t);if(i<0)i=0;const j=Math.min(i+1,tr.t.length-1);
 const f=tr.t[j]>tr.t[i]?Math.min(1,Math.max(0,(t-tr.t[i])/(tr.t[j]-tr.t[i]))):0;
 return[tr.true[0][i]+f*(tr.true[0][j]-tr.true[0][i]),tr.true[1][i]+f*(tr.true[1][j]-tr.true[1][i])]}
// ---- counters ----
const offT=D.messages.t_offered.slice().sort((a,b)=>a-b);
const del=D.messages.t_delivered.map((t,i)=>[t,D.messages.bytes[i]]).filter(x=>x[0]!==null).sort((a,b)=>a[0]-b[0]);
const delT=del.map(x=>x[0]),delB=[];{let s=0;for(const x of del){s+=x[1];delB.push(s)}}
const lcT={intra:[],inter:[]};for(const c of D.closures)lcT[c.kind].push(c.t);
function ateAt(t,which){let s=0,n=0;for(const v of V){const a=D.ate[v];if(!a)continue;const i=le(a.t,t);if(i<0)continue;
 const cnt=a['n_'+which][i];if(cnt>0){s+=Math.sqrt(a['sq_'+which][i]/cnt);n++}}return n?s/n:null}
function counters(t){const d=le(delT,t)+1,o=le(offT,t)+1;
 return{offered:o,delivered:d,lost:o-d,bytes_delivered:d?delB[d-1]:0,intra:le(lcT.intra,t)+1,inter:le(lcT.inter,t)+1,
  ate_m:ateAt(t,'est'),dr_ate_m:ateAt(t,'dr')}}
// ---- drawing ----
const map=document.getElementById('map'),g=map.getContext('2d'),strip=document.getElementById('strip'),sg=strip.getContext('2d');
const B=M.bounds,pad=30,sc=Math.min((map.width-2*pad)/Math.max(B[2]-B[0],1),(map.height-2*pad)/Math.max(B[3]-B[1],1));
const ox=(map.width-sc*(B[2]-B[0]))/2,oy=(map.height-sc*(B[3]-B[1]))/2;
const X=x=>ox+(x-B[0])*sc,Y=y=>map.height-oy-(y-B[1])*sc;
const imgs=D.tiles.map(tl=>{const im=new Image();im.src='data:image/png;base64,'+tl.png;im.onload=()=>draw();return im});
let T=0,drawn={};
function poly(xs,ys,n,col,w,dash,alpha){g.save();g.strokeStyle=col;g.lineWidth=w;g.globalAlpha=alpha;g.setLineDash(dash);g.beginPath();
 let pen=false;for(let i=0;i<n;i++){const x=xs[i],y=ys[i];if(x===null||y===null){pen=false;continue}
 if(pen)g.lineTo(X(x),Y(y));else{g.moveTo(X(x),Y(y));pen=true}}g.stroke();g.restore()}
function draw(){
 g.clearRect(0,0,map.width,map.height);drawn={frames:[],closures:[],tiles:[],landmarks:0,segments:[]};
 // server map tiles, placed with their anchor's estimate as known at t
 D.tiles.forEach((tl,i)=>{const key=tl.vehicle+'|bathy|'+tl.index,a=byKey[key];if(!a||a.t_held>T)return;
  const c=corrAt(tl.vehicle,key,T)||[0,0,0],k=Math.cos(c[2]),s=Math.sin(c[2]);g.save();g.globalAlpha=0.55;
  // canvas = X/Y(R(c)·p + t(c)) for a point p of the tile in the DR frame; the image's top row is north
  g.setTransform(sc*k,-sc*s,-sc*s,-sc*k,X(c[0]),Y(c[1]));g.translate(tl.x0,tl.y0+tl.h);g.scale(1,-1);
  if(imgs[i].complete&&imgs[i].naturalWidth)g.drawImage(imgs[i],0,0,tl.w,tl.h);
  g.restore();drawn.tiles.push(i)});
 g.setTransform(1,0,0,1,0,0);
 for(const v of V){const tr=D.tracks[v],n=le(tr.t,T)+1,col=vcol(v);
  poly(tr.true[0],tr.true[1],n,col,1,[],0.55);poly(tr.dr[0],tr.dr[1],n,col,1.2,[2,3],0.9);
  const ot=onlineTrack(v,T);drawn[v]=ot.length;
  poly(ot.map(p=>p[1]),ot.map(p=>p[2]),ot.length,col,2.6,[],0.95);
  if(n>0){const p=posAt(v,T);g.fillStyle=col;g.beginPath();g.arc(X(p[0]),Y(p[1]),5,0,7);g.fill();
   g.fillStyle='#000';g.fillText(v+(v===M.server?' (server)':''),X(p[0])+7,Y(p[1])-7)}}
 for(const l of D.landmarks){if(l.t>T)continue;g.fillStyle=l.true?'#000':'#d62728';g.fillRect(X(l.x)-1.5,Y(l.y)-1.5,3,3);drawn.landmarks++}
 D.closures.forEach((c,i)=>{if(c.t>T)return;const p=anchorPos(c.va,c.a,T),q=anchorPos(c.vb,c.b,T);drawn.closures.push(i);if(!p||!q)return;
  g.save();g.strokeStyle=c.true_inlier?'#08306b':'#d73027';g.lineWidth=2;g.setLineDash(c.gnc_weight!==null&&c.gnc_weight<0.5?[6,4]:[]);
  g.beginPath();g.moveTo(X(p[0]),Y(p[1]));g.lineTo(X(q[0]),Y(q[1]));g.stroke();g.restore();
  drawn.segments.push(['closure',i,X(p[0]),Y(p[1]),X(q[0]),Y(q[1])])});
 const F=D.frames;
 for(let i=0;i<F.t_tx.length;i++){if(F.t_tx[i]>T)break;if(!(F.cause[i] in AIR))continue;
  if(F.t_end[i]<T-FADE||!(F.src[i] in D.tracks)||!(F.dst[i] in D.tracks))continue;
  const on=F.t_end[i]>=T,p=posAt(F.src[i],T),q=posAt(F.dst[i],T);if(on)drawn.frames.push(i);
  g.save();g.strokeStyle=CAUSE[F.cause[i]]||'#000';g.lineWidth=on?2.2:1.2;g.globalAlpha=on?0.95:0.35*(1-(T-F.t_end[i])/FADE)+0.1;
  g.setLineDash(F.kind[i]==='control'?[3,3]:[]);g.beginPath();g.moveTo(X(p[0]),Y(p[1]));g.lineTo(X(q[0]),Y(q[1]));g.stroke();
  if(on&&F.t_end[i]>F.t_tx[i]){const f=(T-F.t_tx[i])/(F.t_end[i]-F.t_tx[i]);g.fillStyle=g.strokeStyle;g.beginPath();
   g.arc(X(p[0]+f*(q[0]-p[0])),Y(p[1]+f*(q[1]-p[1])),3.5,0,7);g.fill()}g.restore();
  drawn.segments.push(['frame',i,X(p[0]),Y(p[1]),X(q[0]),Y(q[1])])}
 drawStrip();showCounters()}
let stripBoxes=[];
function drawStrip(){sg.clearRect(0,0,strip.width,strip.height);stripBoxes=[];const L=60,W=strip.width-L-6,h=(strip.height-16)/V.length;
 const t0=T-WIN,t1=T+WIN,SX=t=>L+(t-t0)/(t1-t0)*W;const F=D.frames;sg.font='11px sans-serif';
 V.forEach((v,r)=>{const y=4+r*h;sg.fillStyle='#f2f2f2';sg.fillRect(L,y,W,h-3);sg.fillStyle='#000';sg.fillText(v,4,y+h/2+3)});
 const seen=new Set();
 for(let i=0;i<F.t_tx.length;i++){if(F.t_tx[i]>t1)break;if(F.air[i]<=0)continue;
  const rs=V.indexOf(F.src[i]),rd=V.indexOf(F.dst[i]);const k=F.src[i]+'|'+F.msg_id[i]+'|'+F.frame_idx[i]+'|'+F.t_tx[i];
  if(rs>=0&&!seen.has(k)&&F.t_tx[i]+F.air[i]>=t0){seen.add(k);const x0=SX(F.t_tx[i]),x1=SX(F.t_tx[i]+F.air[i]),y=4+rs*h;
   sg.fillStyle='#555';sg.fillRect(x0,y+1,Math.max(1,x1-x0),h/2-3);stripBoxes.push([i,x0,y,x1,y+h/2])}
  if(rd>=0&&F.t_end[i]>=t0){const x0=SX(F.t_end[i]-F.air[i]),x1=SX(F.t_end[i]),y=4+rd*h+h/2-1;
   sg.fillStyle=CAUSE[F.cause[i]];sg.fillRect(x0,y,Math.max(1,x1-x0),h/2-3);stripBoxes.push([i,x0,y,x1,y+h/2])}}
 sg.fillStyle='rgba(255,255,255,0.6)';sg.fillRect(SX(T),0,L+W-SX(T),strip.height-12); // what is still to come
 sg.strokeStyle='#000';sg.beginPath();sg.moveTo(SX(T),0);sg.lineTo(SX(T),strip.height-12);sg.stroke();
 sg.fillStyle='#444';sg.fillText((T-WIN).toFixed(0)+' s',L,strip.height-2);sg.fillText((T+WIN).toFixed(0)+' s',L+W-40,strip.height-2)}
const fmt=(x,d)=>x===null||x===undefined?'n/a':x.toFixed(d);
let C={};
function showCounters(){C=counters(T);const m=D.metrics;
 const rows=[['messages offered',C.offered,m.offered],['delivered',C.delivered,m.delivered],['not delivered (lost or in flight)',C.lost,m.lost],
  ['bytes delivered',C.bytes_delivered,m.bytes_delivered],['closures accepted: intra',C.intra,m.intra],['closures accepted: inter',C.inter,m.inter],
  ['ATE so far, estimate (m)',fmt(C.ate_m,2),fmt(m.ate_m,2)],['ATE so far, DR (m)',fmt(C.dr_ate_m,2),fmt(m.dr_ate_m,2)]];
 document.getElementById('counters').innerHTML='<tr><td></td><td class="v"><b>at t</b></td><td class="v">end</td></tr>'+
  rows.map(r=>'<tr><td>'+r[0]+'</td><td class="v" data-k>'+r[1]+'</td><td class="v" style="color:#888">'+r[2]+'</td></tr>').join('');
 document.getElementById('tlabel').textContent='t = '+T.toFixed(0)+' s / '+T1.toFixed(0)+' s'}
function rowOf(kind,i){if(kind==='closure')return Object.assign({},D.closures[i]);const F=D.frames,o={};for(const k in F)o[k]=F[k][i];return o}
function fmtRow(o){return Object.entries(o).map(([k,v])=>k.padEnd(12)+' '+(typeof v==='number'?+v.toFixed(3):v)).join('\n')}
const tip=document.getElementById('tip');
function near(px,py,s){const dx=s[4]-s[2],dy=s[5]-s[3],L2=dx*dx+dy*dy;let f=L2?((px-s[2])*dx+(py-s[3])*dy)/L2:0;f=Math.max(0,Math.min(1,f));
 return Math.hypot(px-s[2]-f*dx,py-s[3]-f*dy)}
map.addEventListener('mousemove',ev=>{const r=map.getBoundingClientRect(),px=ev.clientX-r.left,py=ev.clientY-r.top;
 let best=null,bd=8;for(const s of drawn.segments){const d=near(px,py,s);if(d<bd){bd=d;best=s}}
 if(best){tip.textContent=best[0]+'\n'+fmtRow(rowOf(best[0],best[1]));tip.style.display='block';tip.style.left=(ev.clientX+14)+'px';tip.style.top=(ev.clientY+10)+'px'}
 else tip.style.display='none'});
strip.addEventListener('mousemove',ev=>{const r=strip.getBoundingClientRect(),px=ev.clientX-r.left,py=ev.clientY-r.top;
 const b=stripBoxes.find(b=>px>=b[1]-2&&px<=b[3]+2&&py>=b[2]&&py<=b[4]);
 if(b){tip.textContent='frame\n'+fmtRow(rowOf('frame',b[0]));tip.style.display='block';tip.style.left=(ev.clientX+14)+'px';tip.style.top=(ev.clientY-160)+'px'}
 else tip.style.display='none'});
map.addEventListener('mouseleave',()=>tip.style.display='none');strip.addEventListener('mouseleave',()=>tip.style.display='none');
// ---- controls ----
const slider=document.getElementById('slider');slider.max=T1;
function setTime(t){T=Math.max(T0,Math.min(T1,+t));slider.value=T;draw()}
slider.addEventListener('input',()=>{setTime(+slider.value)});
let playing=false,last=null;const btn=document.getElementById('play');
function tick(ts){if(!playing)return;if(last!==null){const sp=+document.getElementById('speed').value;setTime(T+(ts-last)/1000*sp);
 if(T>=T1){playing=false;btn.innerHTML='&#9654; play'}}last=ts;requestAnimationFrame(tick)}
btn.addEventListener('click',()=>{playing=!playing;btn.innerHTML=playing?'&#10074;&#10074; pause':'&#9654; play';last=null;if(playing){if(T>=T1)T=0;requestAnimationFrame(tick)}});
document.getElementById('sub').textContent=' seed '+M.seed+' · codec '+M.codec+' · channel '+M.channel+' · '+V.length+' vehicles · server '+M.server;
const leg=[['true track','1px solid'],['DR track','2px dotted'],['online estimate','4px solid']].map(x=>'<div><span class="sw" style="height:0;border-top:'+x[1]+' #444"></span>'+x[0]+'</div>').join('')+
 V.map(v=>'<div><span class="sw" style="background:'+vcol(v)+'"></span>'+v+'</div>').join('')+
 Object.entries(CAUSE).map(([k,c])=>'<div><span class="sw" style="background:'+c+'"></span>frame: '+k+'</div>').join('')+
 '<div><span class="sw" style="background:#08306b"></span>closure: true</div><div><span class="sw" style="background:#d73027"></span>closure: false</div><div>dashed closure: rejected by GNC</div>';
document.getElementById('legend').innerHTML=leg;
window.replay={setTime,time:()=>T,counters:t=>counters(t===undefined?T:t),
 state:()=>({t:T,counters:counters(T),closures:drawn.closures.slice(),frames:drawn.frames.slice(),tiles:drawn.tiles.slice(),landmarks:drawn.landmarks,
  segments:drawn.segments.map(s=>s.slice())}),
 onlineTrack:v=>onlineTrack(v,T),rowOf,meta:M};
const h=/t=([0-9.]+)/.exec(location.hash);setTime(h?+h[1]:0);
})();
</script></body></html>
"""


def render_page(data: dict) -> str:
    """The page with ``data`` inline (``</`` escaped so the JSON cannot close its script)."""
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    title = f"{data['meta'].get('scenario')} seed {data['meta'].get('seed')}"
    title = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return PAGE.replace("__TITLE__", title).replace("__DATA__", blob)
